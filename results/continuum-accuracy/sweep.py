#!/usr/bin/env python3
"""One setting over the 54 scenes of run.py, two runs at a time (one per
core), for choosing settings: which scenes meet the bar, cycles, CPU time.
The CPU times of two sweeps are comparable only if run in the same stretch
of the machine; compare_settings.py measures time side by side.

usage: results/continuum-accuracy/sweep.py NAME 'PRM TEXT' [SHEARZONE]
e.g.   sweep.py zt015 $'subsection Mesh refinement\\n set Zone threshold = 0.15\\nend\\n'
Writes sweeps/NAME.csv (ratio, offset, alpha, path, phi1 and phi2 errors in
deg, point error / R, CPU s, cycles, solver s) and prints the misses and a
summary, as sweeps/NAME.log holds.
"""
import concurrent.futures as cf
import os
import statistics as st
import sys
import tempfile

from compare_settings import SCENES, finish, in_bar, scene, start, within
import compare_settings

here = os.path.dirname(os.path.abspath(__file__))
name, extra = sys.argv[1], sys.argv[2]
if len(sys.argv) > 3:
    compare_settings.exe = sys.argv[3]


def one(job):
    n, (mu1, mu2, offset, alpha) = job
    with tempfile.TemporaryDirectory() as tmp:
        r = finish(*start(tmp, "run", n % 2, scene(mu1, mu2, offset, alpha, "@OUT@") + extra))
    return (round(mu2 / mu1, 1), offset, alpha, r)


with cf.ThreadPoolExecutor(2) as pool:
    results = list(pool.map(one, enumerate(SCENES)))

os.makedirs(os.path.join(here, "sweeps"), exist_ok=True)
partial = os.path.join(here, "sweeps", name + ".csv.partial")
with open(partial, "w") as f:
    f.write(f"# sweep.py {name}, revision {results[0][3]['revision']}\n")
    for ratio, offset, alpha, r in results:
        f.write(",".join(map(str, (ratio, offset, alpha, r["path"], r["phi1"], r["phi2"],
                                   r["point"], round(r["cpu"], 2), r["cycles"]))) + "\n")
os.replace(partial, os.path.join(here, "sweeps", name + ".csv"))
bar = [(ratio, offset, alpha, r) for ratio, offset, alpha, r in results
       if in_bar(offset, alpha, r["path"])]
for ratio, offset, alpha, r in bar:
    if not within(r):
        print(f"  miss ratio {ratio} off {offset} alpha {alpha}: {r['phi1']} {r['phi2']} "
              f"{r['point']} cycles {r['cycles']}")
cpu = [r["cpu"] for *_, r in bar]
print(f"{name}: {sum(within(r) for *_, r in bar)}/{len(bar)} within bar; CPU median "
      f"{st.median(cpu):.2f} s, max {max(cpu):.2f}, total {sum(cpu):.1f}; under 2 s: "
      f"{sum(c < 2 for c in cpu)}")
