#!/usr/bin/env python3
"""Draw refinement.png of a `shearzone study refinement` output directory:
errors against the finest cell size (with a first-order guide) and against
the cumulative wall time.

usage: plot_refinement.py DIR
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLUMNS = [("refraction_point_error", "reported refraction point / R"),
           ("largest_shear_rate_point_error", "largest shear rate on the interface / R"),
           ("zero_crossing_error", "zone centre line on the interface / R"),
           ("u_l1_error", "|u - u_exact|_L1 / (V R)"),
           ("dissipation_error", "relative dissipation error")]


def main(directory):
    with open(os.path.join(directory, "refinement.csv")) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    h = [float(r["min_cell_size"]) for r in rows]
    t = [float(r["cumulative_seconds"]) for r in rows]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.2), dpi=130)
    for key, label in COLUMNS:
        e = [float(r.get(key) or "nan") for r in rows]
        pts = [(x, y, s) for x, y, s in zip(h, e, t) if y == y and y > 0]
        if not pts:
            continue
        ax1.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", ms=3,
                   label=label)
        ax2.loglog([p[2] for p in pts], [p[1] for p in pts], "o-", ms=3,
                   label=label)
    ref = [float(rows[0]["zero_crossing_error"] or "nan")]
    if ref[0] == ref[0] and ref[0] > 0:
        ax1.loglog(h, [ref[0] * x / h[0] for x in h], "k:", lw=0.8,
                   label="first order")
    ax1.invert_xaxis()
    ax1.set_xlabel("finest cell size / R")
    ax1.set_ylabel("error")
    ax2.set_xlabel("cumulative wall time (s)")
    ax1.legend(fontsize=6)
    ax1.grid(True, which="both", lw=0.3)
    ax2.grid(True, which="both", lw=0.3)
    name = os.path.basename(os.path.normpath(directory))
    if name.endswith(".partial"):  # drawn while the output is staged
        name = name[:-len(".partial")]
    fig.suptitle("shearzone study refinement: %s" % name, fontsize=9)
    fig.tight_layout()
    out = os.path.join(directory, "refinement.png")
    fig.savefig(out + ".tmp.png")
    os.replace(out + ".tmp.png", out)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
