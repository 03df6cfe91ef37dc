#!/usr/bin/env python3
"""Draw bench.png of a `shearzone bench continuum` output directory: the
largest angle error, the refraction-point error and the L1 error of u
against the wall time of each run, one line per solver.

usage: plot_bench.py DIR
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PANELS = [("angle", "largest |error| of phi1, phi2 (deg)"),
          ("error_refraction_point_over_R", "refraction point error / R"),
          ("error_u_l1", "|u - u_exact|_L1 / (V R)")]


def value(row, key):
    if key == "angle":
        a = [abs(float(row[k])) for k in ("error_phi1_deg", "error_phi2_deg")]
        return max(a) if all(x == x for x in a) else float("nan")
    x = float(row[key]) if row.get(key) else float("nan")
    return abs(x)


def main(directory):
    with open(os.path.join(directory, "bench.csv")) as f:
        rows = [r for r in csv.DictReader(line for line in f
                                          if not line.startswith("#"))
                if r["status"] == "ok"]
    solvers = []
    for r in rows:
        if r["solver"] not in solvers:
            solvers.append(r["solver"])
    panels = list(PANELS)
    # a nonlocal benchmark has no exact field: its third panel is the
    # zone widths' largest relative difference from the reference
    if all(value(r, "error_u_l1") != value(r, "error_u_l1") for r in rows) and \
            any(value(r, "error_zone_width_relative") == value(r, "error_zone_width_relative")
                for r in rows if "error_zone_width_relative" in r):
        panels[2] = ("error_zone_width_relative",
                     "zone widths: largest relative difference")
    fig, axes = plt.subplots(1, len(panels), figsize=(13, 4.2), dpi=130)
    for ax, (key, label) in zip(axes, panels):
        for s in solvers:
            pts = [(float(r["wall_seconds"]), value(r, key)) for r in rows
                   if r["solver"] == s]
            pts = [p for p in pts if p[1] == p[1] and p[1] > 0]
            if pts:
                ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-",
                          ms=3, label=s)
        ax.set_xlabel("wall time of the run (s, one process)")
        ax.set_ylabel(label)
        ax.grid(True, which="both", lw=0.3)
    axes[0].axhline(0.05, color="k", lw=0.6, ls=":")
    axes[0].axvline(2.0, color="k", lw=0.6, ls=":")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "bench.png"))


if __name__ == "__main__":
    main(sys.argv[1])
