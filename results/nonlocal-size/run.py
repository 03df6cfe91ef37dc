#!/usr/bin/env python3
"""The nonlocal model's centre line against the exact zero-width path as
d / R falls (A = 0.5, slow flow): writes sizes.csv and prints its table.

Usage: results/nonlocal-size/run.py [--binary build/bin/shearzone]
       [--output output/nonlocal-size] [--sizes 0.05,0.025,...]
       [--continuation-cell-size C] [--base-cycles N]
       [--linear-solver direct|gmres-amg] [--table NAME.csv]
Run from the repository root; each size is one `shearzone run` of
tests/continuum/test_nonlocal_run.cc's scene with Grain diameter = d R,
and N (2) adaptive cycles. Without --continuation-cell-size the initial
mesh is refined once more per halving of d (the continuation runs on it)
and the table goes to sizes.csv; with it, every size starts from the
coarse mesh R/8 and the adaptive continuation (Nonlocal
model/Continuation cell size = C) refines it, and the table goes to
sizes_adaptive.csv (--table names another). --linear-solver sets Nonlocal
model/Linear solver (MUMPS or GMRES with the field-split BoomerAMG).
"""
import argparse, csv, json, math, os, subprocess, sys, tempfile, time

SCENE = """
subsection Geometry
  set Radius = 1
  set Interface angle = 30
end
subsection Rheology
  set Model = nonlocal
end
subsection Loading
  set Pressure = 1
  set Wall speed = {V}
end
subsection Material 1
  set Static friction = 0.1
  set Friction increment = 0.2
  set Reference inertial number = 0.3
  set Grain diameter = {d}
  set Grain density = 1
  set Nonlocal amplitude = 0.5
end
subsection Material 2
  set Static friction = 0.37
  set Friction increment = 0.23
  set Reference inertial number = 0.3
  set Grain diameter = {d}
  set Grain density = 1
  set Nonlocal amplitude = 0.5
end
subsection Mesh refinement
  set Initial refinements = {initial}
  set Adaptive cycles = {cycles}
  set Maximum cycles = {cycles}
end
subsection Nonlocal model
  set Continuation cell size = {c}
  set Linear solver = {solver}
end
subsection Output
  set Directory = {out}
  set Write fields = false
  set Write image = false
  set Verbosity = 0
end
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", default="build/bin/shearzone")
    ap.add_argument("--output", default="output/nonlocal-size")
    ap.add_argument("--sizes", default="0.05,0.025,0.0125,0.00625,0.003125")
    ap.add_argument("--wall-speed", type=float, default=1e-3)
    ap.add_argument("--base-cycles", type=int, default=2)
    ap.add_argument("--continuation-cell-size", type=float, default=0.)
    ap.add_argument("--linear-solver", default="direct", choices=["direct", "gmres-amg"])
    ap.add_argument("--table", default="",
                    help="the table's name in the folder of this script "
                         "(default: sizes.csv, or sizes_adaptive.csv with "
                         "--continuation-cell-size)")
    a = ap.parse_args()
    sizes = [float(x) for x in a.sizes.split(",")]
    os.makedirs(a.output, exist_ok=True)
    rows = []
    for k, d in enumerate(sizes):
        cycles = a.base_cycles
        out = os.path.join(a.output, "d%g" % d)
        prm = os.path.join(a.output, "d%g.prm" % d)
        with open(prm, "w") as f:
            # the initial mesh refined once per halving, so that its cells
            # keep their size against A d
            adaptive = a.continuation_cell_size > 0
            f.write(SCENE.format(V=a.wall_speed, d=d, cycles=a.base_cycles,
                                 initial=0 if adaptive else k, out=out,
                                 c=a.continuation_cell_size, solver=a.linear_solver))
        t0 = time.time()
        r = subprocess.run([a.binary, "run", prm], capture_output=True, text=True)
        if r.returncode != 0:
            # the smaller sizes would fail as well: stop, keeping the rows
            last = [l for l in (r.stdout + r.stderr).splitlines() if l.strip()]
            print("d/R = %g failed (exit %d) after %.0f s: %s" % (
                d, r.returncode, time.time() - t0, last[-1] if last else ""))
            break
        s = json.load(open(os.path.join(out, "summary.json")))
        e = s["exact"]
        w = s["zone_width_over_d"]
        mid = lambda m: w[m][1]["width"] if w and w[m][1]["width"] else float("nan")
        rows.append({
            "d_over_R": d, "cycles": cycles, "cells": s["cells"],
            "phi1_deg": s["phi1_deg"], "phi2_deg": s["phi2_deg"],
            "exact_phi1_deg": e["phi1_deg"], "exact_phi2_deg": e["phi2_deg"],
            "error_phi1_deg": s["phi1_deg"] - e["phi1_deg"],
            "error_phi2_deg": s["phi2_deg"] - e["phi2_deg"],
            "angle_uncertainty_deg": s["angle_uncertainty_deg"],
            "width_mid1_over_d": mid("material1"), "width_mid2_over_d": mid("material2"),
            "u_l1": s["deviation_from_quasi_static_limit"]["u_l1"],
            "newton_iterations": s["newton_iterations"],
            "continuation_seconds": s["cycles"][0]["wall_seconds"],
            "solver_seconds": s["wall_seconds"],
            "wall_seconds": time.time() - t0})
        x = rows[-1]
        print("d/R = %-9g cycles %d, %6d cells: phi1 %.3f (%+.3f), phi2 %.3f (%+.3f), "
              "widths %.2f / %.2f d, L1 %.4f, %.1f s" % (
                  d, cycles, x["cells"], x["phi1_deg"], x["error_phi1_deg"],
                  x["phi2_deg"], x["error_phi2_deg"], x["width_mid1_over_d"],
                  x["width_mid2_over_d"], x["u_l1"], x["wall_seconds"]), flush=True)
    if not rows:
        sys.exit("no size converged")
    for i in range(1, len(rows)):
        p, q = rows[i - 1], rows[i]
        rate = lambda key: math.log2(abs(p[key]) / abs(q[key])) if q[key] else float("nan")
        print("  rate %g -> %g: phi1 %.2f, phi2 %.2f, L1 %.2f" % (
            p["d_over_R"], q["d_over_R"], rate("error_phi1_deg"),
            rate("error_phi2_deg"), rate("u_l1")))
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)),
                        a.table or ("sizes_adaptive.csv" if a.continuation_cell_size > 0
                                    else "sizes.csv"))
    with tempfile.NamedTemporaryFile("w", dir=os.path.dirname(path), delete=False,
                                     newline="") as f:
        wr = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        wr.writeheader()
        wr.writerows(rows)
    os.replace(f.name, path)
    print("wrote", path)


if __name__ == "__main__":
    main()
