#!/usr/bin/env python3
"""Where the plateau of the zone position comes from: the default scene on
four coarse meshes (generated at 0.1, 0.115, 0.125 and 0.14 R, not
refined) and on two of subdivided triangles, refined adaptively at a fixed number of cycles (no angle
target) down to a finest cell of about 1e-4 R with Q2, and with Q3 and
with 3 buffer layers on some of them. If the plateau came from the
method (regularisation, measurement, reference), every mesh would give
the same signed error; a bias of the discrete dissipation that depends
on the cells' shape and orientation gives each mesh its own.

usage: results/continuum-refinement-study/meshes.py [SHEARZONE]
Writes meshes.csv (one row per run and cycle: signed errors of the
centre line, the extrapolated centre line and the largest shear rate)
and prints the table that meshes.log holds. Two runs at a time; standard
library only.
"""
import concurrent.futures as cf
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.join(here, "..", "..")
exe = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build", "bin", "shearzone")
scene = open(os.path.join(root, "continuum", "scenes", "default.prm")).read()

# name, coarse cell size, degree, buffer layers, cycles, coarse mesh
Q, T = "quadrilaterals", "subdivided triangles"
RUNS = [("Q2 0.100", 0.1, 2, 1, 9, Q), ("Q2 0.115", 0.115, 2, 1, 9, Q),
        ("Q2 0.125", 0.125, 2, 1, 9, Q), ("Q2 0.140", 0.14, 2, 1, 9, Q),
        ("Q2 0.100 buffer 3", 0.1, 2, 3, 8, Q), ("Q2 0.125 buffer 3", 0.125, 2, 3, 8, Q),
        ("Q3 0.100", 0.1, 3, 1, 9, Q), ("Q3 0.125", 0.125, 3, 1, 9, Q),
        ("Q3 0.140", 0.14, 3, 1, 9, Q),
        ("Q2 0.100 subdivided triangles", 0.1, 2, 1, 8, T),
        ("Q2 0.125 subdivided triangles", 0.125, 2, 1, 8, T)]


def one(run):
    name, size, degree, buffer, cycles, kind = run
    with tempfile.TemporaryDirectory() as tmp:
        prm = os.path.join(tmp, "scene.prm")
        with open(prm, "w") as f:
            f.write(scene.replace("set Directory = output/default",
                                  f"set Directory = {tmp}/out\n  set Verbosity = 0\n"
                                  "  set Write fields = false\n  set Write image = false"))
            f.write("subsection Mesh refinement\n"
                    f"  set Coarse mesh = {kind}\n  set Coarse cell size = {size}\n  set Initial refinements = 0\n"
                    f"  set Polynomial degree = {degree}\n  set Buffer layers = {buffer}\n"
                    f"  set Adaptive cycles = {cycles}\n  set Maximum cycles = {cycles}\n"
                    "  set Target angle accuracy = 0\nend\n")
        subprocess.run([exe, "run", prm], check=True, stdout=subprocess.DEVNULL)
        s = json.load(open(os.path.join(tmp, "out", "summary.json")))
    rows, t = [], 0.
    for c in s["cycles"]:
        e = c["errors"]
        t += c["wall_seconds"]
        rows.append({"run": name, "coarse_cell_size": size, "degree": degree,
                     "buffer_layers": buffer, "coarse_mesh": kind, "cycle": c["cycle"],
                     "cells": c["cells"], "dofs": c["dofs"],
                     "min_cell_size": c["min_cell_size"],
                     "centre_line_phi1_error_deg": e["centre_line_phi1_deg"],
                     "centre_line_point_error": e["zero_crossing_over_R"],
                     "extrapolated_phi1_error_deg": e.get("extrapolated_phi1_deg", math.nan),
                     "largest_shear_rate_phi1_error_deg": e["largest_shear_rate_phi1_deg"],
                     "cumulative_seconds": t, "revision": s["revision"]})
    return rows


with cf.ThreadPoolExecutor(2) as pool:
    results = list(pool.map(one, RUNS))

rows = [r for rs in results for r in rs]
with open(os.path.join(here, "meshes.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    w.writeheader()
    w.writerows(rows)

print("revision", rows[0]["revision"])
print("signed phi1 error of the centre line on the interface (deg; phi2's is"
      " about -1.86 times it), its point error / R, and the observed rate of"
      " the point error over each halving of h, last four cycles of each run")
for rs in results:
    last = rs[-4:]
    print(f"\n{rs[0]['run']}: {rs[-1]['cells']} cells at h = {rs[-1]['min_cell_size']:.2e} R,"
          f" {rs[-1]['cumulative_seconds']:.1f} s in all")
    prev = None
    for r in last:
        rate = ""
        if prev is not None:
            rate = "  rate %.2f" % (math.log(prev["centre_line_point_error"] / r["centre_line_point_error"])
                                    / math.log(prev["min_cell_size"] / r["min_cell_size"]))
        print(f"  h = {r['min_cell_size']:.2e}  centre line {r['centre_line_phi1_error_deg']:+.5f} deg"
              f" {r['centre_line_point_error']:.2e} R  extrapolated {r['extrapolated_phi1_error_deg']:+.5f}"
              f"  largest shear rate {r['largest_shear_rate_phi1_error_deg']:+.5f}{rate}")
        prev = r
