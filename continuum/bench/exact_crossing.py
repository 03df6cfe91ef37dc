#!/usr/bin/python3
"""Exact reference for a scene whose geodesic crosses the interface once.

    /usr/bin/python3 exact_crossing.py ALPHA_DEG OFFSET MU1 MU2 OUT.json [V p]

Minimises mu1 |A - P| + mu2 |P - B| over P on the interface chord (a convex
function of the coordinate s: golden-section search) and writes an "exact"
object in the form of shearzone's summary.json.  Only for scenes where A and
B lie in different materials (the straight crossing); shearzone's own exact
reference (split_cylinder.cc) also handles paths along the interface.  Used
for the README's second scene; the bench hands the peers shearzone's.
"""
import json
import math
import sys

import numpy as np

sys.path.insert(0, __file__.rsplit("/", 1)[0] if "/" in __file__ else ".")
import measure_p1 as mp  # noqa: E402


def main(argv):
    if len(argv) < 6:
        sys.stderr.write(__doc__)
        return 2
    alpha, c, mu1, mu2 = map(float, argv[1:5])
    V = float(argv[6]) if len(argv) > 6 else 0.01
    p = float(argv[7]) if len(argv) > 7 else 1000.0
    sc = mp.Scene(alpha, c)
    dA, dB = sc.A @ sc.n - c, sc.B @ sc.n - c
    if not dA * dB < 0:
        sys.stderr.write("exact_crossing: A and B are not in different materials\n")
        return 1
    hc = math.sqrt(1 - c * c)
    cost = lambda s: mu1 * np.linalg.norm(sc.A - sc.point(s)) + mu2 * np.linalg.norm(sc.point(s) - sc.B)
    lo, hi = -hc, hc
    g = (math.sqrt(5) - 1) / 2
    for _ in range(200):
        x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
        if cost(x1) < cost(x2):
            hi = x2
        else:
            lo = x1
    s = 0.5 * (lo + hi)
    P = sc.point(s)
    f1, f2 = sc.angles(P)
    out = {"path": "crossing", "phi1_deg": math.degrees(f1), "phi2_deg": math.degrees(f2),
           "refraction_point": P.tolist(), "snell_ratio": mu2 / mu1, "exit_point": None,
           "vertices": [sc.A.tolist(), P.tolist(), sc.B.tolist()], "dissipation": p * V * cost(s)}
    with open(argv[5], "w") as f:
        json.dump(out, f)
    print(f"s = {s:.6f}, phi1 = {out['phi1_deg']:.4f}, phi2 = {out['phi2_deg']:.4f} deg, "
          f"sin ratio {math.sin(f1) / math.sin(f2):.6f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
