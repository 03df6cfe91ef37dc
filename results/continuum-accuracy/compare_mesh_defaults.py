#!/usr/bin/env python3
"""Side by side, scene by scene: the mesh defaults before 72a8c94
(Initial refinements 2, Adaptive cycles 4, Maximum cycles 7) against the
current ones, the same binary, CPU time of each run. The 18 scenes of
ratio 3.7 (mu_s 0.1 / 0.37); with any argument all 54 of run.py.

usage: results/continuum-accuracy/compare_mesh_defaults.py [all]
"""
import os, subprocess, resource, json, sys, tempfile, statistics as st
here = os.path.dirname(os.path.abspath(__file__))
exe = os.path.join(here, "../../build/bin/shearzone")
old = "subsection Mesh refinement\n set Initial refinements = 2\n set Adaptive cycles = 4\n set Maximum cycles = 7\nend\n"
res = []
with tempfile.TemporaryDirectory() as tmp:
    for mu1, mu2 in [(0.1, 0.37)] + ([(0.3, 0.36), (0.037, 0.37)] if len(sys.argv) > 1 else []):
        for offset in (-0.5, 0.0, 0.5):
            for alpha in (0, 15, 30, 45, 60, 75):
                t = {}
                for arm in ("old", "new"):
                    out = os.path.join(tmp, "run"); prm = os.path.join(tmp, "s.prm")
                    open(prm, "w").write(f"subsection Geometry\n set Interface angle = {alpha}\n set Interface offset = {offset}\nend\n"
                        f"subsection Material 1\n set Static friction = {mu1}\nend\nsubsection Material 2\n set Static friction = {mu2}\nend\n"
                        f"subsection Output\n set Directory = {out}\n set Verbosity = 0\n set Write fields = false\n set Write image = false\nend\n" + (old if arm == "old" else ""))
                    b = resource.getrusage(resource.RUSAGE_CHILDREN)
                    subprocess.run([exe, "run", prm], check=True, stdout=subprocess.DEVNULL)
                    a = resource.getrusage(resource.RUSAGE_CHILDREN)
                    t[arm] = a.ru_utime - b.ru_utime + a.ru_stime - b.ru_stime
                res.append((mu2 / mu1, offset, alpha, t["old"], t["new"]))
                print(f"ratio {mu2/mu1:.1f} offset {offset} alpha {alpha}: old {t['old']:.2f} s, new {t['new']:.2f} s, new/old {t['new']/t['old']:.2f}", flush=True)
r = [n / o for _, _, _, o, n in res]
print(f"scenes {len(res)}: new/old CPU median {st.median(r):.2f}, range {min(r):.2f}-{max(r):.2f}; total {sum(o for *_, o, n in res):.1f} -> {sum(n for *_, o, n in res):.1f} s; median {st.median(o for *_, o, n in res):.2f} -> {st.median(n for *_, o, n in res):.2f} s")
