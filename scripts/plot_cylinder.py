#!/usr/bin/env python3
"""Draw the pictures of a split-cylinder run (`shearzone dem` with
Box/Walls = split cylinder), after the paper's Fig. 1:

* spheres.png (Fig. 1b): the spheres projected on the cross-section,
  coloured by material, the slow ones (mean axial velocity over the window
  within +-V/4, the zone) in black, the wall spheres in grey;
* shear_rate.png (Fig. 1c): the coarse-grained shear-rate map with the
  interface, the measured refraction point and centre-line point, and the
  lines from the cut points A and B to the refraction point.

usage: plot_cylinder.py DIR
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402


def table(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def interface(ax, alpha, offset):
    n = (math.cos(alpha), -math.sin(alpha))
    t = (math.sin(alpha), math.cos(alpha))
    h = math.sqrt(max(0.0, 1.0 - offset * offset))
    xs = [offset * n[0] + s * t[0] for s in (-h, h)]
    ys = [offset * n[1] + s * t[1] for s in (-h, h)]
    ax.plot(xs, ys, "-", color="tab:red", lw=1.2, label="interface")
    return n, t


def point_from_angles(alpha, offset, phi1, phi2):
    """Refraction point from phi1 (angle at A to the interface normal):
    intersect the line from A at that angle with the interface."""
    n = (math.cos(alpha), -math.sin(alpha))
    t = (math.sin(alpha), math.cos(alpha))
    best = None
    for k in range(-2000, 2001):
        s = k / 2000.0
        p = (offset * n[0] + s * t[0], offset * n[1] + s * t[1])
        v = (p[0] + 1.0, p[1])
        ang = math.degrees(math.acos(abs(v[0] * n[0] + v[1] * n[1])
                                     / math.hypot(*v)))
        if best is None or abs(ang - phi1) < best[0]:
            best = (abs(ang - phi1), p)
    return best[1]


def main(directory):
    summary = json.load(open(os.path.join(directory, "summary.json")))
    alpha = math.radians(summary["interface_angle_deg"])
    offset = summary["interface_offset_over_R"]
    mu = summary.get("frictions", ["?", "?"])

    spheres = table(os.path.join(directory, "spheres.csv"))
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    colours = {"0": "#9ecae1", "1": "#fdae6b"}
    groups = {"free0": [], "free1": [], "slow": [], "wall": []}
    for s in spheres:
        c = Circle((float(s["x_over_R"]), float(s["y_over_R"])),
                   float(s["radius_over_R"]))
        if s["group"] != "0":
            groups["wall"].append(c)
        elif abs(float(s["mean_vz_over_V"])) < 0.25:
            groups["slow"].append(c)
        else:
            groups["free" + s["material"]].append(c)
    for key, colour in (("free0", colours["0"]), ("free1", colours["1"]),
                        ("slow", "k"), ("wall", "0.6")):
        ax.add_collection(PatchCollection(groups[key], facecolor=colour,
                                          edgecolor="none", alpha=0.6))
    interface(ax, alpha, offset)
    ax.plot([], [], "o", color=colours["0"], label="mu = %s (side of A)" % mu[0])
    ax.plot([], [], "o", color=colours["1"], label="mu = %s" % mu[1])
    ax.plot([], [], "o", color="k", label="|<v_z>| < V/4 (zone)")
    ax.set_xlim(-1.15, 1.15)
    ax.set_ylim(-1.15, 1.15)
    ax.set_aspect("equal")
    ax.set_xlabel("x / R")
    ax.set_ylabel("y / R")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("spheres, axial projection (%d)" % summary["spheres"])
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "spheres.png"), dpi=120)
    plt.close(fig)

    fields = table(os.path.join(directory, "fields.csv"))
    xs = sorted({float(r["x_over_R"]) for r in fields})
    ys = sorted({float(r["y_over_R"]) for r in fields})
    ix = {x: i for i, x in enumerate(xs)}
    iy = {y: j for j, y in enumerate(ys)}

    def on_grid(key, keep):
        # the column key of the rows that keep(row) accepts, NaN elsewhere
        g = [[float("nan")] * len(xs) for _ in ys]
        for r in fields:
            if r["valid"] == "1" and keep(r):
                g[iy[float(r["y_over_R"])]][ix[float(r["x_over_R"])]] = \
                    float(r[key])
        return g

    grid = on_grid("shear_rate_ti", lambda r: True)
    fig, ax = plt.subplots(figsize=(6, 5))
    m = ax.pcolormesh(xs, ys, grid, shading="nearest", cmap="magma")
    fig.colorbar(m, ax=ax, label="shear rate x t_i")
    interface(ax, alpha, offset)
    p = point_from_angles(alpha, offset, summary["phi1_deg"],
                          summary["phi2_deg"])
    ax.plot([-1, p[0], 1], [0, p[1], 0], "--", color="w", lw=1,
            label="A - refraction point - B")
    ax.plot([p[0]], [p[1]], "o", color="cyan", label="largest shear rate")
    if summary.get("zone_crosses_interface"):
        q = point_from_angles(alpha, offset, summary["centre_line_phi1_deg"],
                              summary["centre_line_phi2_deg"])
        ax.plot([q[0]], [q[1]], "s", color="lime", label="centre line")
    ax.set_aspect("equal")
    ax.set_xlabel("x / R")
    ax.set_ylabel("y / R")
    ax.set_title("phi1 = %.1f +- %.1f, phi2 = %.1f +- %.1f deg"
                 % (summary["phi1_deg"], summary["phi1_deg_err"],
                    summary["phi2_deg"], summary["phi2_deg_err"]))
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "shear_rate.png"), dpi=120)
    plt.close(fig)

    # the local friction |sigma_nz| / sigma_nn where the grains flow (shear
    # rate above a fifth of the largest; elsewhere the direction n of grad u
    # is noise)
    rates = [float(r["shear_rate_ti"]) for r in fields if r["valid"] == "1"]
    top = max(rates) if rates else 0.
    mu = on_grid("friction", lambda r: float(r["shear_rate_ti"]) > 0.2 * top
                 and float(r["friction"]) > 0.)
    fig, ax = plt.subplots(figsize=(6, 5))
    m = ax.pcolormesh(xs, ys, mu, shading="nearest", cmap="viridis")
    fig.colorbar(m, ax=ax, label="local friction |sigma_nz| / sigma_nn")
    interface(ax, alpha, offset)
    ax.set_aspect("equal")
    ax.set_xlabel("x / R")
    ax.set_ylabel("y / R")
    ax.set_title("zone friction: %.3f +- %.3f (material 1), "
                 "%.3f +- %.3f (material 2)"
                 % (summary["zone_friction1"], summary["zone_friction1_err"],
                    summary["zone_friction2"], summary["zone_friction2_err"]),
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "friction.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    main(sys.argv[1])
