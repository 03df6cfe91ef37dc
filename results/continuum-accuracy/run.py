#!/usr/bin/env python3
"""The bar of issue 3 over its scene family: alpha in {0, 15, ..., 75} deg,
friction ratios 1.2, 3.7 and 10, offsets -0.5, 0, +0.5 R, default settings,
one process each. Records the errors of the reported phi1, phi2 and
refraction point (the extrapolated centre line by default) and of the same
from the largest shear rate and from the centre line on the last mesh, the
estimated uncertainty, cells, cycles, wall and CPU time.

usage: results/continuum-accuracy/run.py [SHEARZONE]
Writes scenes.csv next to this script; standard library only.
"""
import csv
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(os.path.dirname(here))
exe = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build/bin/shearzone")
pairs = [(0.3, 0.36), (0.1, 0.37), (0.037, 0.37)]
rows = []
with tempfile.TemporaryDirectory() as tmp:
    for mu1, mu2 in pairs:
        for offset in (-0.5, 0.0, 0.5):
            for alpha in (0, 15, 30, 45, 60, 75):
                out = os.path.join(tmp, "run")
                prm = os.path.join(tmp, "scene.prm")
                with open(prm, "w") as f:
                    f.write(f"subsection Geometry\n set Interface angle = {alpha}\n"
                            f" set Interface offset = {offset}\nend\n"
                            f"subsection Material 1\n set Static friction = {mu1}\nend\n"
                            f"subsection Material 2\n set Static friction = {mu2}\nend\n"
                            f"subsection Output\n set Directory = {out}\n set Verbosity = 0\n"
                            " set Write fields = false\n set Write image = false\nend\n")
                before = resource.getrusage(resource.RUSAGE_CHILDREN)
                t0 = time.time()
                subprocess.run([exe, "run", prm], check=True, stdout=subprocess.DEVNULL)
                wall = time.time() - t0
                after = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
                s = json.load(open(os.path.join(out, "summary.json")))
                e = s["errors"]
                row = dict(mu1=mu1, mu2=mu2, ratio=round(mu2 / mu1, 2), offset=offset,
                           alpha_deg=alpha, path=s["exact"]["path"],
                           cycles=len(s["cycles"]) - 1, cells=s["cells"],
                           run_wall_seconds=round(wall, 2), run_cpu_seconds=round(cpu, 2),
                           solver_seconds=round(s["wall_seconds"], 2),
                           angle_uncertainty_deg=s["angle_uncertainty_deg"],
                           revision=s["revision"])
                for k in ("phi1_deg", "phi2_deg", "refraction_point_over_R",
                          "largest_shear_rate_phi1_deg", "largest_shear_rate_phi2_deg",
                          "largest_shear_rate_point_over_R",
                          "centre_line_phi1_deg", "centre_line_phi2_deg",
                          "zero_crossing_over_R", "u_l1", "dissipation_relative"):
                    row[k] = e.get(k)
                rows.append(row)
                print(" ".join(f"{k}={row[k]}" for k in ("ratio", "offset", "alpha_deg", "path",
                      "phi1_deg", "phi2_deg", "refraction_point_over_R", "centre_line_phi2_deg",
                      "cycles", "run_cpu_seconds")), flush=True)
fields = list(rows[0].keys())
tmpfile = os.path.join(here, "scenes.csv.partial")
with open(tmpfile, "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=fields)
    w.writeheader()
    w.writerows(rows)
os.replace(tmpfile, os.path.join(here, "scenes.csv"))
