#!/usr/bin/env python3
"""The nonlocal model's prediction for the split cylinder beyond the DEM's
sizes: systems A and C at alpha = 30 deg, the validation campaign's scene
of R = 65 r_min (results/validation/refraction/runs/*_R65_*.nonlocal.prm:
the calibrated laws, A = 0.454 / 0.488 / 0.450, V = 0.06 m/s, p = 100 Pa)
with its radius doubled and quadrupled (R = 130 and 260 r_min, the grains
and the wall speed kept), beside the campaign's own R = 40 and 65 runs.
Writes predictions.csv: centre-line and largest-shear-rate angles, the
sin-ratio of each, the zone widths over d at the stations, cells, wall
time.

    results/nonlocal-paper-size/run.py build/bin/shearzone [R ...]

A radius already solved (its summary.json in runs/) is not solved again;
the radii given are solved for A and C in parallel (two processes).
"""
import csv
import json
import math
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CAMPAIGN = os.path.join(ROOT, "results/validation/refraction/runs")
# initial refinements: cells of at most about 3 A d / R (the solver's
# advice); A d / R = 0.0082 at R = 130 r_min, 0.0041 at 260
INITIAL_REFINEMENTS = {130: 3, 260: 4}
# adaptive cycles after the initial mesh: at R = 130 the first mesh's
# angles were within 0.001 deg (A) and 0.009 deg (C) of the third's, and
# at R = 260 the initial mesh alone takes 10-20 minutes
CYCLES = {130: 2, 260: 0}


def scene(system, radius_rmin):
    src = os.path.join(CAMPAIGN, f"{system}_alpha30_R65_L20_I0.03.nonlocal.prm")
    text = open(src).read()
    r65 = float(re.search(r"set Radius = ([0-9.eE+-]+)", text).group(1))
    text = re.sub(r"set Radius = [0-9.eE+-]+",
                  f"set Radius = {r65 * radius_rmin / 65.0!r}", text)
    out = os.path.join(HERE, "runs", f"{system}_R{radius_rmin}")
    text = re.sub(r"set Directory = .*", f"set Directory = {out}", text)
    return text, out


def solve(shearzone, system, radius_rmin, wait=True):
    text, out = scene(system, radius_rmin)
    if os.path.exists(os.path.join(out, "summary.json")):
        return out if wait else None
    os.makedirs(os.path.join(HERE, "runs"), exist_ok=True)
    prm = out + ".prm"
    with open(prm, "w") as f:
        f.write(text)
    cmd = [shearzone, "run", prm,
           "--set", f"Mesh refinement/Initial refinements={INITIAL_REFINEMENTS[radius_rmin]}",
           "--set", f"Mesh refinement/Adaptive cycles={CYCLES[radius_rmin]}",
           "--set", f"Mesh refinement/Maximum cycles={CYCLES[radius_rmin]}"]
    print(" ".join(cmd), flush=True)
    log = open(out + ".log", "w")
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    if not wait:
        return proc
    if proc.wait() != 0:
        raise SystemExit(f"{' '.join(cmd)} failed: see {out}.log")
    return out


def row(system, radius_rmin, directory):
    j = json.load(open(os.path.join(directory, "summary.json")))
    s = lambda a, b: math.sin(math.radians(a)) / math.sin(math.radians(b))
    r = {"system": system, "R_over_rmin": radius_rmin,
         "centre_phi1_deg": j["centre_line_phi1_deg"],
         "centre_phi2_deg": j["centre_line_phi2_deg"],
         "lsr_phi1_deg": j["largest_shear_rate_phi1_deg"],
         "lsr_phi2_deg": j["largest_shear_rate_phi2_deg"],
         "exact_phi1_deg": j["exact"]["phi1_deg"],
         "exact_phi2_deg": j["exact"]["phi2_deg"],
         "cells": j["cells"], "wall_seconds": j["wall_seconds"],
         "revision": j["revision"]}
    r["centre_sin_ratio"] = s(r["centre_phi1_deg"], r["centre_phi2_deg"])
    r["lsr_sin_ratio"] = s(r["lsr_phi1_deg"], r["lsr_phi2_deg"])
    r["exact_sin_ratio"] = s(r["exact_phi1_deg"], r["exact_phi2_deg"])
    w = j["zone_width_over_d"]
    for m in ("material1", "material2"):
        for k, st in enumerate(w[m] if w else []):
            r[f"{m}_width_{k + 1}"] = st["width"]
    return r


def main():
    shearzone = sys.argv[1]
    radii = [int(x) for x in sys.argv[2:]] or [130, 260]
    # the radii's solves, A and C at once
    for radius in radii:
        procs = [solve(shearzone, s, radius, wait=False) for s in ("A", "C")]
        for p in procs:
            if p is not None and p.wait() != 0:
                raise SystemExit(f"{' '.join(p.args)} failed: see its log")
    rows = []
    for system in ("A", "C"):
        for radius in (40, 65):
            d = os.path.join(CAMPAIGN, f"{system}_alpha30_R{radius}_L20_I0.03.nonlocal")
            if os.path.exists(os.path.join(d, "summary.json")):
                rows.append(row(system, radius, d))
        for radius in radii:
            rows.append(row(system, radius, solve(shearzone, system, radius)))
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(os.path.join(HERE, "predictions.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(f"{r['system']} R = {r['R_over_rmin']:3d}: centre {r['centre_phi1_deg']:.2f}/"
              f"{r['centre_phi2_deg']:.2f} (sin-ratio {r['centre_sin_ratio']:.3f}), "
              f"largest shear rate {r['lsr_phi1_deg']:.2f}/{r['lsr_phi2_deg']:.2f} "
              f"({r['lsr_sin_ratio']:.3f}), exact {r['exact_sin_ratio']:.3f}, "
              f"{r['cells']} cells, {r['wall_seconds']:.0f} s")


if __name__ == "__main__":
    main()
