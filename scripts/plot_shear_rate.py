#!/usr/bin/env python3
"""Draw shear_rate.png of a `shearzone run` output directory.

Reads DIR/cells.csv (cell polygons, shear rate, material) and
DIR/summary.json (scene, measured refraction point, exact path) and writes
DIR/shear_rate.png: the shear-rate map on a logarithmic colour scale, the
material interface, the exact zero-width path (Fermat's principle) and the
measured refraction point with its lines to the cut points.

usage: plot_shear_rate.py DIR
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402


def main(directory):
    data = np.loadtxt(os.path.join(directory, "cells.csv"), delimiter=",",
                      skiprows=1, ndmin=2)
    with open(os.path.join(directory, "summary.json")) as f:
        summary = json.load(f)
    scene = summary["scene"]
    R = scene["radius"]
    alpha = math.radians(scene["interface_angle_deg"])
    c = scene["interface_offset"]

    polygons = data[:, :8].reshape(-1, 4, 2)
    rate = data[:, 8]
    positive = rate[rate > 0]
    vmax = positive.max() if positive.size else 1.0
    # Rates below 1e-4 of the largest are rigid motion for the eye.
    norm = LogNorm(vmin=vmax * 1e-4, vmax=vmax)

    fig, ax = plt.subplots(figsize=(6.4, 6.0), dpi=150)
    coll = PolyCollection(polygons, array=np.clip(rate, vmax * 1e-4, None),
                          cmap="inferno", norm=norm, edgecolors="face",
                          linewidths=0.2, antialiaseds=False)
    ax.add_collection(coll)
    fig.colorbar(coll, ax=ax, label="shear rate |grad u| (1/s)", shrink=0.8)

    t = np.array([math.sin(alpha), math.cos(alpha)])
    n = np.array([math.cos(alpha), -math.sin(alpha)])
    a = math.sqrt(R * R - c * c)
    chord = np.array([c * n - a * t, c * n + a * t])
    ax.plot(chord[:, 0], chord[:, 1], color="cyan", lw=1.0,
            label="material interface")

    exact = np.array(summary["exact"]["vertices"])
    ax.plot(exact[:, 0], exact[:, 1], "--", color="lime", lw=1.0,
            label="exact path (%s)" % summary["exact"]["path"])
    A, B = np.array([-R, 0.0]), np.array([R, 0.0])
    if summary["refraction_point"] is not None:
        P = np.array(summary["refraction_point"])
        ax.plot([A[0], P[0], B[0]], [A[1], P[1], B[1]], ":", color="white",
                lw=0.8)
        ax.plot(P[0], P[1], "o", ms=4, mfc="none", color="white",
                label="refraction point (%s): phi1 = %.3f, phi2 = %.3f deg"
                % (summary.get("refraction_point_estimate", "largest shear rate"),
                   summary["phi1_deg"], summary["phi2_deg"]))
    else:
        # no refraction point: zoom where the exact path is closest to the
        # interface
        P = exact[len(exact) // 2]
    phi = np.linspace(0, 2 * math.pi, 400)
    ax.plot(R * np.cos(phi), R * np.sin(phi), color="0.5", lw=0.8)

    # Zoom on the refraction point, with the cell edges.
    zoom = ax.inset_axes([0.62, 0.03, 0.36, 0.36])
    zcoll = PolyCollection(polygons, array=np.clip(rate, vmax * 1e-4, None),
                           cmap="inferno", norm=norm, edgecolors="0.6",
                           linewidths=0.15)
    zoom.add_collection(zcoll)
    zoom.plot(chord[:, 0], chord[:, 1], color="cyan", lw=0.8)
    zoom.plot(exact[:, 0], exact[:, 1], "--", color="lime", lw=0.8)
    if summary["refraction_point"] is not None:
        zoom.plot(P[0], P[1], "o", ms=3, mfc="none", color="white")
    half = 0.06 * R
    zoom.set_xlim(P[0] - half, P[0] + half)
    zoom.set_ylim(P[1] - half, P[1] + half)
    zoom.set_aspect("equal")
    zoom.set_xticks([])
    zoom.set_yticks([])
    ax.indicate_inset_zoom(zoom, edgecolor="white")

    ax.set_aspect("equal")
    ax.set_xlim(-1.05 * R, 1.05 * R)
    ax.set_ylim(-1.05 * R, 1.05 * R)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    mu = scene["static_friction"]
    ax.set_title("alpha = %g deg, offset = %g, mu_s = %g / %g"
                 % (scene["interface_angle_deg"], c, mu[0], mu[1]),
                 fontsize=9)
    ax.legend(loc="lower left", fontsize=6, framealpha=0.6)
    fig.tight_layout()
    out = os.path.join(directory, "shear_rate.png")
    fig.savefig(out + ".tmp.png")
    os.replace(out + ".tmp.png", out)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
