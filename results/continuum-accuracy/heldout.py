#!/usr/bin/env python3
"""The bar of issue 3 on scenes that chose none of the defaults.

run.py, estimators.py and the sweeps behind the default settings all use
the same 54 grid scenes (alpha in steps of 15 deg, three friction pairs,
offsets -0.5, 0, +0.5 R). The bar is stated for the whole family: alpha
in [0, 75] deg, friction ratios 1.2 to 10, offsets within 0.5 R. This
script draws scenes from that family at random (fixed seed, stratified:
each of the three coordinates is cut into N equal strata and each stratum
is used once, a Latin hypercube), runs each with the default settings,
one at a time on CPU 0, and counts the scenes within the bar among those
whose exact path crosses the interface once away from a cut point.

    alpha   uniform in [0, 75] deg
    ratio   log-uniform in [1.2, 10] (mu2 / mu1, material 1 holds A)
    offset  uniform in [-0.5, 0.5] R
    mu2     uniform in [0.30, 0.40], mu1 = mu2 / ratio (with --ratios below
            1: mu1 uniform in [0.30, 0.40], mu2 = mu1 ratio)

usage: results/continuum-accuracy/heldout.py [--n N] [--seed S] [--ratios LO,HI] [SHEARZONE]
Writes heldout.csv and heldout.log next to this script (atomically);
standard library only. Default: N = 60, seed 1.
"""
import argparse
import csv
import json
import math
import os
import random
import statistics as st
import sys
import tempfile

import compare_settings
from compare_settings import crossing_to_cut_point, finish, in_bar_exact, scene, start

here = os.path.dirname(os.path.abspath(__file__))


def draw(n, seed, ratios=(1.2, 10.)):
    rng = random.Random(seed)
    strata = []
    for _ in range(3):
        s = list(range(n))
        rng.shuffle(s)
        strata.append(s)
    scenes = []
    for k in range(n):
        u = [(strata[d][k] + rng.random()) / n for d in range(3)]
        alpha = 75. * u[0]
        lo, hi = math.log(ratios[0]), math.log(ratios[1])
        ratio = math.exp(lo + u[1] * (hi - lo))
        offset = -0.5 + u[2]
        strong = 0.30 + 0.10 * rng.random()
        mu1, mu2 = (strong / ratio, strong) if ratio >= 1. else (strong, strong * ratio)
        scenes.append((round(mu1, 6), round(mu2, 6), round(offset, 6), round(alpha, 6)))
    return scenes


def atomic_write(path, text):
    with open(path + ".partial", "w") as f:
        f.write(text)
    os.replace(path + ".partial", path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=60)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--ratios", default="1.2,10", metavar="LO,HI",
                    help="range of mu2 / mu1 (below 1: A in the stronger material)")
    ap.add_argument("shearzone", nargs="?", default=compare_settings.exe)
    args = ap.parse_args()
    rows = []
    lines = []

    def say(line):
        print(line, flush=True)
        lines.append(line)

    with tempfile.TemporaryDirectory() as tmp:
        ratios = tuple(float(x) for x in args.ratios.split(","))
        for k, (mu1, mu2, offset, alpha) in enumerate(draw(args.n, args.seed, ratios)):
            r = finish(*start(tmp, "run", 0, scene(mu1, mu2, offset, alpha, "@OUT@"),
                              args.shearzone))
            s = json.load(open(os.path.join(tmp, "run", "summary.json")))
            ex = s["exact"]
            near = crossing_to_cut_point(ex)
            in_bar = in_bar_exact(ex)
            ok = compare_settings.within(r) if in_bar else None
            row = dict(mu1=mu1, mu2=mu2, ratio=round(mu2 / mu1, 4), offset=offset,
                       alpha_deg=alpha, path=ex["path"],
                       crossing_to_cut_point_over_R=None if near is None else round(near, 4),
                       in_bar=in_bar, within_bar=ok, cycles=r["cycles"],
                       run_cpu_seconds=round(r["cpu"], 2),
                       angle_uncertainty_deg=s["angle_uncertainty_deg"],
                       phi1_deg=r["phi1"], phi2_deg=r["phi2"],
                       refraction_point_over_R=r["point"],
                       centre_line_phi1_deg=s["errors"].get("centre_line_phi1_deg"),
                       centre_line_phi2_deg=s["errors"].get("centre_line_phi2_deg"),
                       zero_crossing_over_R=s["errors"].get("zero_crossing_over_R"),
                       revision=r["revision"])
            rows.append(row)
            say(f"{k + 1:3d}/{args.n} ratio {row['ratio']:5.2f} offset {offset:+.3f} "
                f"alpha {alpha:5.2f} ({ex['path']}{'' if in_bar or ex['path'] != 'crossing' else ', at a cut point'}): "
                f"{compare_settings.describe(r)}"
                + ("" if ok is None else ("  within" if ok else "  OUTSIDE the bar")))
    fields = list(rows[0].keys())
    with tempfile.NamedTemporaryFile("w", delete=False, dir=here, suffix=".partial",
                                     newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    os.replace(f.name, os.path.join(here, "heldout.csv"))
    bar = [r for r in rows if r["in_bar"]]
    cpu = [r["run_cpu_seconds"] for r in bar]
    say(f"\nheldout.py --n {args.n} --seed {args.seed} --ratios {args.ratios}: revision {rows[0]['revision']}; "
        f"{len(bar)} of {len(rows)} scenes cross the interface once away from a cut point")
    say(f"within the bar (0.05 deg, 1e-3 R): {sum(r['within_bar'] for r in bar)} of {len(bar)}; "
        f"worst angle error {max(max(abs(r['phi1_deg']), abs(r['phi2_deg'])) for r in bar):.3f} deg, "
        f"worst point error {max(r['refraction_point_over_R'] for r in bar):.1e} R")
    say(f"CPU time: median {st.median(cpu):.2f} s, under 2 s: {sum(c < 2. for c in cpu)} of "
        f"{len(bar)}; cycles: " + ", ".join(
            f"{c}: {sum(r['cycles'] == c for r in bar)}"
            for c in sorted({r['cycles'] for r in bar})))
    for r in bar:
        if not r["within_bar"] or r["run_cpu_seconds"] >= 2.:
            say(f"  ratio {r['ratio']:.2f} offset {r['offset']:+.3f} alpha {r['alpha_deg']:.2f}: "
                f"{r['phi1_deg']:+.3f} / {r['phi2_deg']:+.3f} deg, point "
                f"{r['refraction_point_over_R']:.1e} R, {r['cycles']} cycles, "
                f"{r['run_cpu_seconds']:.2f} s")
    atomic_write(os.path.join(here, "heldout.log"), "\n".join(lines) + "\n")


if __name__ == "__main__":
    sys.exit(main())
