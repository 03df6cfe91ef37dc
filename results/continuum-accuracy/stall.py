#!/usr/bin/env python3
"""Is the centre line's stall between cycles 3 and 4 of ratio 10 / offset
+0.5 / alpha 45 a property of the discrete zone, or of the refined region
or the Newton tolerance? Runs the scene with 6 fixed cycles (no stopping
rule) under each variant and prints the centre line's phi2 per cycle, the
first-order extrapolation, Newton iterations and cells. Exact phi2: 4.341 deg.

usage: results/continuum-accuracy/stall.py [SHEARZONE]
Prints to standard output (stall.log holds a run); one run at a time.
"""
import json
import os
import sys
import tempfile

from compare_settings import finish, scene, start
import compare_settings

if len(sys.argv) > 1:
    compare_settings.exe = sys.argv[1]

VARIANTS = [("default (1 buffer layer, threshold 0.15, tolerance 1e-5)", "")]
VARIANTS += [(f"buffer layers {b}, zone threshold {t}",
              f"subsection Mesh refinement\n set Buffer layers = {b}\n"
              f" set Zone threshold = {t}\nend\n")
             for b, t in [(1, 0.05), (2, 0.15), (2, 0.05), (3, 0.15), (3, 0.05)]]
VARIANTS += [(f"Newton tolerance {tol}",
              f"subsection Nonlinear solver\n set Tolerance = {tol}\nend\n")
             for tol in ("1e-7", "1e-9")]
FIXED = "subsection Mesh refinement\n set Adaptive cycles = 6\n set Target angle accuracy = 0\nend\n"

for name, extra in VARIANTS:
    with tempfile.TemporaryDirectory() as tmp:
        r = finish(*start(tmp, "run", 0, scene(0.037, 0.37, 0.5, 45, "@OUT@") + FIXED + extra))
        s = json.load(open(os.path.join(tmp, "run", "summary.json")))
    c = s["cycles"]
    print(f"{name} (revision {r['revision']}):")
    print("  centre line phi2:", " ".join(f"{x['centre_line_phi2_deg']:.4f}" for x in c))
    print("  extrapolated:    ", " ".join(f"{x['extrapolated_phi2_deg']:.4f}" for x in c[1:]))
    print("  Newton its:", [x["newton_iterations"] for x in c],
          f" cells {s['cells']}, CPU {r['cpu']:.2f} s", flush=True)
