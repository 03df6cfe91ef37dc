#!/usr/bin/env python3
"""Accuracy and run time of `shearzone run` over interface angles and
friction pairs (the bar of issue 2: |error| < 0.5 deg, < 30 s on one core).

usage: results/continuum-alpha-sweep/run.py [SHEARZONE] [extra prm lines]
Writes angles.csv and README.md next to this script. Standard library only.
"""
import csv
import json
import os
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(os.path.dirname(here))
exe = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build/bin/shearzone")
extra = "\n".join(sys.argv[2:])

pairs = [(0.1, 0.37), (0.23, 0.37)]
alphas = [0, 15, 30, 45, 60]
rows = []
with tempfile.TemporaryDirectory() as tmp:
    for mu1, mu2 in pairs:
        for alpha in alphas:
            out = os.path.join(tmp, "run_%g_%g_%g" % (mu1, mu2, alpha))
            prm = os.path.join(tmp, "scene.prm")
            with open(prm, "w") as f:
                f.write(f"""subsection Geometry
  set Interface angle = {alpha}
end
subsection Material 1
  set Static friction = {mu1}
end
subsection Material 2
  set Static friction = {mu2}
end
subsection Output
  set Directory = {out}
  set Verbosity = 0
  set Write fields = false
  set Write image = false
end
{extra}
""")
            subprocess.run([exe, "run", prm], check=True,
                           stdout=subprocess.DEVNULL)
            with open(os.path.join(out, "summary.json")) as f:
                s = json.load(f)
            e = s["exact"]
            row = dict(mu1=mu1, mu2=mu2, alpha_deg=alpha,
                       phi1_deg=s["phi1_deg"], phi2_deg=s["phi2_deg"],
                       phi1_exact=e["phi1_deg"], phi2_exact=e["phi2_deg"],
                       phi1_error=s["errors"]["phi1_deg"],
                       phi2_error=s["errors"]["phi2_deg"],
                       point_error_over_R=s["errors"]["refraction_point_over_R"],
                       dissipation_error=s["errors"]["dissipation_relative"],
                       cells=s["cells"], dofs=s["dofs"],
                       newton=s["newton_iterations"],
                       wall_seconds=s["wall_seconds"], revision=s["revision"])
            rows.append(row)
            print("mu = %.2f/%.2f alpha = %2d: phi1 %.3f (%+.3f) phi2 %.3f "
                  "(%+.3f) cells %d  %.1f s" % (
                      mu1, mu2, alpha, row["phi1_deg"], row["phi1_error"],
                      row["phi2_deg"], row["phi2_error"], row["cells"],
                      row["wall_seconds"]), flush=True)

with open(os.path.join(here, "angles.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    w.writeheader()
    for r in rows:
        w.writerow({k: (("%.6g" % v) if isinstance(v, float) else v)
                    for k, v in r.items()})
worst = max(max(abs(r["phi1_error"]), abs(r["phi2_error"])) for r in rows)
slowest = max(r["wall_seconds"] for r in rows)
print("worst angle error %.3f deg, slowest run %.1f s" % (worst, slowest))
