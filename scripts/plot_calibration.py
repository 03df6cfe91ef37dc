#!/usr/bin/env python3
"""Draw the pictures of a `shearzone calibrate` campaign directory:

* mu_eff_vs_mu.png: the quasi-static effective friction against the
  microscopic friction (the paper's Fig. 3), with error bars;
* mu_of_I.png: mu_eff against the inertial number per friction, with the
  fitted mu(I) law (solid) and power law (dashed);
* residuals.png: normalised residuals of both fits per friction.

usage: plot_calibration.py DIR
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def f(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def main(directory):
    points = rows(os.path.join(directory, "points.csv"))
    table = rows(os.path.join(directory, "mu_eff.csv"))
    fits = rows(os.path.join(directory, "fits.csv"))
    frictions = sorted({f(r["mu"]) for r in points})
    colours = plt.cm.viridis([i / max(1, len(frictions) - 1)
                              for i in range(len(frictions))])

    if table:
        fig, ax = plt.subplots(figsize=(5, 4))
        ax.errorbar([f(r["mu"]) for r in table],
                    [f(r["mu_eff"]) for r in table],
                    yerr=[f(r["mu_eff_err"]) for r in table],
                    fmt="o", capsize=3, color="k")
        ax.set_xlabel("microscopic friction $\\mu$")
        ax.set_ylabel("quasi-static $\\mu_{eff}$")
        ax.set_title("effective friction (plane shear, I -> 0)")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(directory, "mu_eff_vs_mu.png"), dpi=120)
        plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for mu, c in zip(frictions, colours):
        pts = sorted((f(r["I"]), f(r["mu_eff"]), f(r["mu_eff_err"]))
                     for r in points if f(r["mu"]) == mu)
        ax.errorbar([p[0] for p in pts], [p[1] for p in pts],
                    yerr=[p[2] for p in pts], fmt="o", color=c, capsize=2,
                    label="$\\mu$ = %g" % mu)
        lo, hi = pts[0][0], pts[-1][0]
        grid = [lo * 0.5 * (hi * 2 / (lo * 0.5)) ** (k / 100.)
                for k in range(101)]
        for fit in fits:
            if f(fit["mu"]) != mu:
                continue
            c0, c1, th = f(fit["c0"]), f(fit["c1"]), f(fit["theta"])
            if fit["form"] == "mu(I)":
                ys = [c0 + c1 * x / (th + x) for x in grid]
                ax.plot(grid, ys, "-", color=c, lw=1)
            else:
                ys = [c0 + c1 * x ** th for x in grid]
                ax.plot(grid, ys, "--", color=c, lw=1)
    ax.set_xscale("log")
    ax.set_xlabel("inertial number I")
    ax.set_ylabel("$\\mu_{eff} = \\sigma_{xy} / \\sigma_{yy}$")
    ax.set_title("solid: mu(I) law, dashed: power law")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "mu_of_I.png"), dpi=120)
    plt.close(fig)

    if fits:
        fig, ax = plt.subplots(figsize=(6, 3.5))
        for fit in fits:
            res = [f(x) for x in fit["residuals"].split(";") if x]
            mu = f(fit["mu"])
            off = -0.01 if fit["form"] == "mu(I)" else 0.01
            ax.plot([mu + off] * len(res), res,
                    "o" if fit["form"] == "mu(I)" else "s",
                    color="C0" if fit["form"] == "mu(I)" else "C1",
                    ms=4, alpha=0.8)
        ax.plot([], [], "o", color="C0", label="mu(I) law")
        ax.plot([], [], "s", color="C1", label="power law")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel("microscopic friction $\\mu$")
        ax.set_ylabel("residual / error")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(directory, "residuals.png"), dpi=120)
        plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    main(sys.argv[1])
