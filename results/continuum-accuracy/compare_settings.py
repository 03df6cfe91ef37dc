#!/usr/bin/env python3
"""Two settings side by side on the scenes of run.py: for each scene the two
runs start together, one pinned to each core (the cores swapped from one
scene to the next), so that both see the same moment of the machine. Prints
per scene the errors, cycles and CPU time of each, then the bar's count
(phi1, phi2 within 0.05 deg and the point within 1e-3 R, over the 45 scenes
with one crossing away from a cut point) and the CPU time ratio.

usage: results/continuum-accuracy/compare_settings.py [SHEARZONE]
The two settings are OLD and NEW below (both written out, so the comparison
does not depend on the defaults of the binary).
"""
import json
import math
import os
import statistics as st
import subprocess
import sys
import tempfile

OLD = ("old: Zone threshold 0.25, Adaptive cycles 5",
       "subsection Mesh refinement\n set Zone threshold = 0.25\n set Adaptive cycles = 5\nend\n")
NEW = ("new: Zone threshold 0.15, Adaptive cycles 4",
       "subsection Mesh refinement\n set Zone threshold = 0.15\n set Adaptive cycles = 4\nend\n")

here = os.path.dirname(os.path.abspath(__file__))
exe = os.path.join(here, "../../build/bin/shearzone")  # or the first argument


def scene(mu1, mu2, offset, alpha, out):
    return (f"subsection Geometry\n set Interface angle = {alpha}\n set Interface offset = {offset}\nend\n"
            f"subsection Material 1\n set Static friction = {mu1}\nend\n"
            f"subsection Material 2\n set Static friction = {mu2}\nend\n"
            f"subsection Output\n set Directory = {out}\n set Verbosity = 0\n"
            " set Write fields = false\n set Write image = false\nend\n")


def start(tmp, arm, core, text, binary=None):
    out = os.path.join(tmp, arm)
    prm = os.path.join(tmp, arm + ".prm")
    with open(prm, "w") as f:
        f.write(text.replace("@OUT@", out))
    # GNU time's user + system seconds of the run alone
    proc = subprocess.Popen(["taskset", "-c", str(core), "/usr/bin/time", "-f", "%U %S",
                             binary or exe, "run", prm], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    return proc, out


def finish(proc, out):
    _, err = proc.communicate()
    if proc.returncode != 0:
        raise SystemExit(f"run failed ({out}):\n{err}")
    user, system = map(float, err.strip().splitlines()[-1].split())
    s = json.load(open(os.path.join(out, "summary.json")))
    e = s["errors"]
    return dict(cpu=user + system, cycles=len(s["cycles"]) - 1, path=s["exact"]["path"],
                phi1=e.get("phi1_deg"), phi2=e.get("phi2_deg"),
                point=e.get("refraction_point_over_R"), revision=s["revision"])


def within(r):
    return (r["phi1"] is not None and abs(r["phi1"]) <= 0.05 and abs(r["phi2"]) <= 0.05
            and abs(r["point"]) <= 1e-3)


# the 54 scenes of run.py: friction pairs x offsets x alpha
SCENES = [(mu1, mu2, offset, alpha) for mu1, mu2 in [(0.3, 0.36), (0.1, 0.37), (0.037, 0.37)]
          for offset in (-0.5, 0.0, 0.5) for alpha in (0, 15, 30, 45, 60, 75)]


def in_bar(offset, alpha, path):
    """One of the 45 scenes of the bar: one crossing, not at a cut point."""
    return path == "crossing" and not (alpha == 60 and offset == 0.5)


# a crossing closer than this (in R) to a cut point is at the cut point: the
# two segments of the path are not resolved apart there (the grid's scenes at
# alpha 60 and offset +0.5 have it exactly at B)
CUT_POINT_DISTANCE = 0.02


def crossing_to_cut_point(exact):
    """Distance (R) of the exact path's crossing from the nearer cut point;
    None where the exact path does not cross the interface once."""
    if exact.get("path") != "crossing":
        return None
    p = exact["refraction_point"]
    return min(math.hypot(p[0] - v[0], p[1] - v[1])
               for v in (exact["vertices"][0], exact["vertices"][-1]))


def in_bar_exact(exact):
    """in_bar from summary.json's exact object, for any scene (on the grid of
    run.py it selects the same 45)."""
    d = crossing_to_cut_point(exact)
    return d is not None and d > CUT_POINT_DISTANCE


def describe(r):
    return (f"{r['cpu']:.2f} s, {r['cycles']} cycles, errors "
            + ("-" if r["phi1"] is None else
               f"{r['phi1']:+.3f} / {r['phi2']:+.3f} deg, point {r['point']:.1e}"))


def main(old_exe=None, new_exe=None, old_text=None, new_text=None, sequential=False):
    """Each scene with OLD's and NEW's settings (or the texts given), run by
    old_exe and new_exe (default: the one binary); sequential: one run at
    a time on core 0, the two in turn (which goes first alternates)."""
    old_text = OLD[1] if old_text is None else old_text
    new_text = NEW[1] if new_text is None else new_text
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n, (mu1, mu2, offset, alpha) in enumerate(SCENES):
            body = scene(mu1, mu2, offset, alpha, "@OUT@")
            cores = (0, 1) if n % 2 == 0 else (1, 0)
            if sequential:
                order = ("old", "new") if n % 2 == 0 else ("new", "old")
                got = {}
                for arm in order:
                    text, binary = (old_text, old_exe) if arm == "old" else (new_text, new_exe)
                    got[arm] = finish(*start(tmp, arm, 0, body + text, binary))
                old, new = got["old"], got["new"]
            else:
                a = start(tmp, "old", cores[0], body + old_text, old_exe)
                b = start(tmp, "new", cores[1], body + new_text, new_exe)
                old, new = finish(*a), finish(*b)
            rows.append((mu2 / mu1, offset, alpha, old, new))
            print(f"ratio {mu2 / mu1:.1f} offset {offset:+.1f} alpha {alpha:2d} ({old['path']}):"
                  f" old {describe(old)} | new {describe(new)}", flush=True)

    bar = [(o, w) for ratio, off, alpha, o, w in rows if in_bar(off, alpha, o["path"])]
    if old_exe or new_exe:
        print(f"\nold: revision {rows[0][3]['revision']}; new: revision {rows[0][4]['revision']}")
    else:
        print(f"\nrevision {rows[0][3]['revision']}; {OLD[0]}; {NEW[0]}")
    for name, k in (("old", 0), ("new", 1)):
        print(f"{name}: {sum(within(p[k]) for p in bar)} of {len(bar)} within the bar; CPU median "
              f"{st.median(p[k]['cpu'] for p in bar):.2f} s, total {sum(p[k]['cpu'] for p in bar):.1f} s"
              f" (all {len(rows)}: {sum(r[3 + k]['cpu'] for r in rows):.1f} s); under 2 s: "
              f"{sum(p[k]['cpu'] < 2. for p in bar)}")
    ratios = [w["cpu"] / o["cpu"] for o, w in bar]
    print(f"new/old CPU per scene: median {st.median(ratios):.2f}, "
          f"range {min(ratios):.2f}-{max(ratios):.2f}")


if __name__ == "__main__":
    if len(sys.argv) > 1:
        exe = sys.argv[1]
    main()
