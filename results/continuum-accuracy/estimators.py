#!/usr/bin/env python3
"""The three refraction-point estimates side by side, cycle by cycle, on the
54 scenes of run.py: each scene runs with a fixed number of cycles (7, no
target), two at a time (one per core), and every cycle's errors of the
largest-shear-rate point, the centre line and the extrapolated centre line
are read from its summary.json. Prints per estimate and cycle the number of
the 45 bar scenes within 0.05 deg (phi1 and phi2) and 1e-3 R, and the worst
angle error; then, for the default stopping rule (at least Adaptive cycles
4, then more while the estimated uncertainty exceeds a target), the count
within the bar and the cycles it takes, for several targets, from the same
runs (the refinement does not depend on the target).

usage: results/continuum-accuracy/estimators.py [--heldout N --seed S] [SHEARZONE]
Keeps the summaries in estimators/ (one per scene) and writes
estimators.log beside this script. With --heldout, the N scenes that
heldout.py draws with seed S instead of the grid (those whose exact path
crosses once away from a cut point are the bar's), kept in
estimators_heldout_seedS/ with estimators_heldout_seedS.log.
"""
import argparse
import concurrent.futures as cf
import json
import os
import shutil
import sys
import tempfile

from compare_settings import SCENES, finish, in_bar_exact, scene, start
import compare_settings
import heldout

here = os.path.dirname(os.path.abspath(__file__))
ap = argparse.ArgumentParser(description="the refraction-point estimates cycle by cycle")
ap.add_argument("--heldout", type=int, default=0, metavar="N")
ap.add_argument("--seed", type=int, default=1)
ap.add_argument("shearzone", nargs="?", default=compare_settings.exe)
args = ap.parse_args()
compare_settings.exe = args.shearzone
CYCLES = 7
EXTRA = ("subsection Mesh refinement\n set Adaptive cycles = %d\n set Maximum cycles = %d\n"
         " set Target angle accuracy = 0\nend\n" % (CYCLES, CYCLES))
store = os.path.join(here, "estimators" + (f"_heldout_seed{args.seed}" if args.heldout else ""))
ESTIMATES = [("largest shear rate", "largest_shear_rate_", "largest_shear_rate_point_over_R"),
             ("centre line", "centre_line_", "zero_crossing_over_R"),
             ("extrapolated centre line", "extrapolated_", "extrapolated_point_over_R")]


def one(job):
    n, (mu1, mu2, offset, alpha) = job
    with tempfile.TemporaryDirectory() as tmp:
        proc, out = start(tmp, "run", n % 2, scene(mu1, mu2, offset, alpha, "@OUT@") + EXTRA)
        finish(proc, out)
        name = (f"ratio{mu2 / mu1:.3f}_offset{offset:+.4f}_alpha{alpha:.3f}.json" if args.heldout
                else f"ratio{mu2 / mu1:.1f}_offset{offset:+.1f}_alpha{alpha}.json")
        shutil.copy(os.path.join(out, "summary.json"), os.path.join(store + ".partial", name))
    return json.load(open(os.path.join(store + ".partial", name)))


def within(e, prefix, point_key):
    if e.get(prefix + "phi1_deg") is None:
        return False, float("inf")
    worst = max(abs(e[prefix + "phi1_deg"]), abs(e[prefix + "phi2_deg"]))
    return worst <= 0.05 and abs(e[point_key]) <= 1e-3, worst


def main():
    shutil.rmtree(store + ".partial", ignore_errors=True)
    os.makedirs(store + ".partial")
    with cf.ThreadPoolExecutor(2) as pool:
        summaries = list(pool.map(one, enumerate(
            heldout.draw(args.heldout, args.seed) if args.heldout else SCENES)))
    shutil.rmtree(store, ignore_errors=True)
    os.replace(store + ".partial", store)
    bar = [s for s in summaries if in_bar_exact(s["exact"])]
    lines = [f"estimators.py{f' --heldout {args.heldout} --seed {args.seed}' if args.heldout else ''}: "
             f"{len(bar)} bar scenes, {CYCLES} cycles each, revision {summaries[0]['revision']}",
             "within the bar (and worst angle error, deg) at cycle k:"]
    for name, prefix, point_key in ESTIMATES:
        cells = []
        for k in range(1, CYCLES + 1):
            res = [within(s["cycles"][k]["errors"], prefix, point_key) for s in bar]
            cells.append(f"{k}: {sum(r[0] for r in res):2d} ({max(r[1] for r in res):.3f})")
        lines.append(f"  {name:25s} " + "  ".join(cells))
    lines.append("stopping rule of the default estimate (reported angles' change since the "
                 "previous cycle), from cycle 4 on:")
    for target in (0.05, 0.03, 0.02):
        ok, cycles = 0, []
        for s in bar:
            k = 4
            while k < CYCLES and not (s["cycles"][k]["angle_uncertainty_deg"] is not None and
                                      s["cycles"][k]["angle_uncertainty_deg"] <= target):
                k += 1
            ok += within(s["cycles"][k]["errors"], "", "refraction_point_over_R")[0]
            cycles.append(k)
        lines.append(f"  target {target}: {ok} of {len(bar)} within the bar; cycles: "
                     + ", ".join(f"{c}: {cycles.count(c)}" for c in sorted(set(cycles))))
    lines.append("misses at target 0.05:")
    for s in bar:
        k = 4
        while k < CYCLES and not (s["cycles"][k]["angle_uncertainty_deg"] is not None and
                                  s["cycles"][k]["angle_uncertainty_deg"] <= 0.05):
            k += 1
        e = s["cycles"][k]["errors"]
        if not within(e, "", "refraction_point_over_R")[0]:
            sc = s["scene"]
            lines.append(f"  ratio {sc['static_friction'][1] / sc['static_friction'][0]:.2f} "
                         f"offset {sc['interface_offset']:+.3f} alpha "
                         f"{sc['interface_angle_deg']:.2f}: cycle {k}, errors "
                         f"{e['phi1_deg']:+.3f} / {e['phi2_deg']:+.3f} deg, point "
                         f"{e['refraction_point_over_R']:.1e} R, estimate "
                         f"{s['cycles'][k]['angle_uncertainty_deg']:.3f} deg")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    log = store + ".log"
    with open(log + ".partial", "w") as f:
        f.write(text)
    os.replace(log + ".partial", log)


if __name__ == "__main__":
    main()
