#!/usr/bin/env python3
"""Stability stress test of `shearzone run` (issue 3, item 4).

Runs scenes at the edges of the parameter space: friction ratios 1 to 20,
interface angles up to 85 deg, offsets up to 0.9 R on both sides (zones that
run along the interface), eps down to 1e-8 V/R, very coarse initial meshes,
the rate-dependent mu(I) law at several wall speeds, and 2 MPI processes.
Each case must either converge to the right answer (checked against the
exact zero-width reference where one exists) or stop with a clear
diagnostic (exit code 3 and a message); a NaN in the output, a crash or an
answer outside the tolerance is a failure.

usage: results/continuum-stress/run.py [SHEARZONE] [--nonlocal]
(--nonlocal: only the nonlocal model's cases, into cases_nonlocal.csv)
Writes cases.csv and prints the table; standard library only.
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(os.path.dirname(here))
args = [a for a in sys.argv[1:] if not a.startswith("--")]
exe = args[0] if args else os.path.join(root, "build/bin/shearzone")

# tolerances of "the right answer" at the default resolution
ANGLE_TOL = 0.5       # deg, crossing zones
DISSIPATION_TOL = 0.02  # relative, every quasi-static zone
L1_TOL = 0.06         # |u - u_exact|_L1 / (V R)
TARGET = 0.05         # deg, the default Target angle accuracy


def scene(alpha=30, mu1=0.1, mu2=0.37, offset=0.0, extra=""):
    return f"""subsection Geometry
  set Interface angle = {alpha}
  set Interface offset = {offset}
end
subsection Material 1
  set Static friction = {mu1}
end
subsection Material 2
  set Static friction = {mu2}
end
{extra}"""


def solver(**kw):
    lines = "".join(f"  set {k.replace('_', ' ')} = {v}\n" for k, v in kw.items())
    return f"subsection Nonlinear solver\n{lines}end\n"


def mesh(**kw):
    lines = "".join(f"  set {k.replace('_', ' ')} = {v}\n" for k, v in kw.items())
    return f"subsection Mesh refinement\n{lines}end\n"


def mu_i(V):
    return (f"subsection Rheology\n  set Model = mu(I)\nend\n"
            f"subsection Loading\n  set Wall speed = {V}\nend\n"
            "subsection Material 1\n  set Friction increment = 0.26\nend\n"
            "subsection Material 2\n  set Friction increment = 0.26\nend\n")


cases = []
for r in [1.0, 1.2, 3.7, 10, 20]:
    cases.append((f"ratio {r:g}", scene(mu1=round(0.4 / r, 6), mu2=0.4), 1))
for a in [0, 45, 75, 80, 85]:
    cases.append((f"alpha {a}", scene(alpha=a), 1))
for c in [-0.9, -0.5, 0.5, 0.9]:
    cases.append((f"offset {c:+g}", scene(offset=c), 1))
for a, c in [(60, 0.9), (60, -0.9), (80, 0.5), (45, 0.9)]:
    cases.append((f"alpha {a} offset {c:+g}", scene(alpha=a, offset=c), 1))
for a, c, r in [(30, 0.9, 20), (75, -0.5, 10), (85, 0.9, 20)]:
    cases.append((f"alpha {a} offset {c:+g} ratio {r}",
                  scene(alpha=a, offset=c, mu1=round(0.4 / r, 6), mu2=0.4), 1))
for e in [1e-4, 1e-6, 1e-8]:
    cases.append((f"eps {e:g}", scene(extra=solver(Final_regularisation=e)), 1))
cases.append(("coarse 1.0, no initial refinement",
              scene(extra=mesh(Coarse_cell_size=1.0, Initial_refinements=0)), 1))
cases.append(("coarse 0.5, no initial refinement, alpha 60",
              scene(alpha=60, extra=mesh(Coarse_cell_size=0.5, Initial_refinements=0)), 1))
# orientation bias: different coarse meshes of one scene, at the default
# resolution (generated at 0.1 to 0.14 R, not refined) and, as before
# a80bcf5, generated at 0.2 to 0.35 R and refined once
for a in [15, 60]:
    for h in [0.1, 0.115, 0.125, 0.14]:
        cases.append((f"coarse mesh {h}, alpha {a}",
                      scene(alpha=a, extra=mesh(Coarse_cell_size=h, Initial_refinements=0)), 1))
    for h in [0.2, 0.25, 0.3, 0.35]:
        cases.append((f"coarse mesh {h} refined once, alpha {a}",
                      scene(alpha=a, extra=mesh(Coarse_cell_size=h, Initial_refinements=1)), 1))
for V in [1e-4, 1e-2, 1, 10]:
    cases.append((f"mu(I) V {V:g} m/s", scene(extra=mu_i(V)), 1))
cases.append(("2 processes, default", scene(), 2))
cases.append(("2 processes, alpha 60 offset +0.9", scene(alpha=60, offset=0.9), 2))
cases.append(("2 processes, ratio 20 eps 1e-6",
              scene(mu1=0.02, mu2=0.4, extra=solver(Final_regularisation=1e-6)), 2))
cases.append(("2 processes, mu(I) V 1", scene(extra=mu_i(1)), 2))


def nonlocal_model(A=0.48, d=0.05, V=1e-2, mu_increment=0.26, solver=""):
    """The nonlocal model with the mu(I) law (R = 1 m, p = 1 kPa, rho_s =
    2500), amplitude A and grain diameter d (m, so d / R) per material;
    solver: entries of subsection Nonlocal model."""
    mats = "".join(f"subsection Material {m}\n  set Friction increment = "
                   f"{mu_increment}\n  set Nonlocal amplitude = {A}\n"
                   f"  set Grain diameter = {d}\nend\n" for m in (1, 2))
    return (f"subsection Rheology\n  set Model = nonlocal\nend\n"
            f"subsection Loading\n  set Wall speed = {V}\nend\n" + mats +
            (f"subsection Nonlocal model\n{solver}end\n" if solver else ""))


ADAPTIVE = "  set Continuation cell size = 2\n"


NONLOCAL = [
    ("nonlocal A 0.48 d/R 0.05", scene(extra=nonlocal_model()), 1),
    ("nonlocal A 5 (large)", scene(extra=nonlocal_model(A=5)), 1),
    ("nonlocal A 0.05 (small)", scene(extra=nonlocal_model(A=0.05)), 1),
    ("nonlocal d/R 0.01", scene(extra=nonlocal_model(d=0.01)), 1),
    ("nonlocal d/R 1e-3", scene(extra=nonlocal_model(d=1e-3)), 1),
    ("nonlocal V 1e-4 m/s (slow)", scene(extra=nonlocal_model(V=1e-4)), 1),
    ("nonlocal V 10 m/s (fast)", scene(extra=nonlocal_model(V=10)), 1),
    ("nonlocal mu near mu_s everywhere (0.36 / 0.37)",
     scene(mu1=0.36, mu2=0.37, extra=nonlocal_model(V=1e-4)), 1),
    ("nonlocal both cut points in material 1 (alpha 60 offset +0.9)",
     scene(alpha=60, offset=0.9, extra=nonlocal_model()), 1),
    ("nonlocal 2 processes", scene(extra=nonlocal_model()), 2),
    ("nonlocal A 0.05 (small), adaptive continuation",
     scene(extra=nonlocal_model(A=0.05, solver=ADAPTIVE)), 1),
    ("nonlocal d/R 0.01, adaptive continuation",
     scene(extra=nonlocal_model(d=0.01, solver=ADAPTIVE)), 1),
    ("nonlocal d/R 1e-3, adaptive continuation",
     scene(extra=nonlocal_model(d=1e-3, solver=ADAPTIVE)), 1),
    ("nonlocal gmres-amg",
     scene(extra=nonlocal_model(solver="  set Linear solver = gmres-amg\n")), 1),
    ("nonlocal gmres-amg 2 processes",
     scene(extra=nonlocal_model(solver="  set Linear solver = gmres-amg\n")), 2),
]
cases += NONLOCAL
if "--nonlocal" in sys.argv:
    cases = NONLOCAL


def judge_nonlocal(s):
    """'correct' or 'WRONG: why' for a finished nonlocal run: where the
    exact zero-width zone crosses the interface, the nonlocal centre line
    lies between the straight cut and that path (phi2_exact - 0.5 <= phi2
    <= phi1 <= phi1_exact + 0.5 deg, the refraction of a finite-width
    zone), and its widths are positive numbers."""
    bad = []
    e = s["exact"]
    if e["path"] == "crossing":
        if not s["zone_crosses_interface"]:
            bad.append("zone misses the interface")
        else:
            p1, p2 = s["phi1_deg"], s["phi2_deg"]
            if not (e["phi2_deg"] - ANGLE_TOL <= p2 <= p1 <= e["phi1_deg"] + ANGLE_TOL):
                bad.append("centre line %.3f / %.3f deg outside the straight cut "
                           "and the exact path (%.3f / %.3f)" % (
                               p1, p2, e["phi1_deg"], e["phi2_deg"]))
            w = s.get("zone_width_over_d") or {}
            widths = [x["width"] for m in ("material1", "material2")
                      for x in w.get(m, [])]
            if not widths or not all(x is not None and x > 0 for x in widths):
                bad.append("zone widths %s" % widths)
    return "correct" if not bad else "WRONG: " + "; ".join(bad)


def finite_everywhere(x):
    if isinstance(x, float):
        return math.isfinite(x)
    if isinstance(x, dict):
        return all(finite_everywhere(v) for v in x.values())
    if isinstance(x, list):
        return all(finite_everywhere(v) for v in x)
    return True


def judge(s):
    """'correct', 'flagged: ...' (outside the tolerance, and the run said
    that its estimated uncertainty is above its target) or 'WRONG: why'
    for a finished quasi-static run."""
    e, err = s["exact"], s["errors"]
    bad = []
    if abs(err["dissipation_relative"]) > DISSIPATION_TOL:
        bad.append("dissipation off by %.3g" % err["dissipation_relative"])
    if err["u_l1"] > L1_TOL:
        bad.append("L1(u) %.3g" % err["u_l1"])
    if e["path"] == "crossing":
        if not s["zone_crosses_interface"]:
            bad.append("zone misses the interface")
        else:
            for k in ("phi1_deg", "phi2_deg"):
                if abs(err[k]) > ANGLE_TOL:
                    bad.append("%s off by %.3g deg" % (k, err[k]))
    if not bad:
        return "correct"
    u = s.get("angle_uncertainty_deg")
    if u is not None and u > TARGET:
        return ("flagged: %s; the run warned (estimated uncertainty %.3g deg)"
                % ("; ".join(bad), u))
    return "WRONG: " + "; ".join(bad)


rows = []
env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
with tempfile.TemporaryDirectory() as tmp:
    for i, (name, text, procs) in enumerate(cases):
        out = os.path.join(tmp, "case%d" % i)
        prm = os.path.join(tmp, "case%d.prm" % i)
        with open(prm, "w") as f:
            f.write(text + f"subsection Output\n  set Directory = {out}\n"
                    "  set Verbosity = 0\n  set Write fields = false\n"
                    "  set Write image = false\nend\n")
        cmd = ([exe] if procs == 1 else
               ["mpirun", "-np", str(procs), "--oversubscribe", exe]) + ["run", prm]
        t0 = time.time()
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=900, env=env)
            rc, stderr = p.returncode, p.stderr
        except subprocess.TimeoutExpired:
            rc, stderr = -1, "timeout after 900 s"
        wall = time.time() - t0
        row = dict(case=name, processes=procs, exit_code=rc, wall_seconds=round(wall, 2))
        summary_file = os.path.join(out, "summary.json")
        if rc == 0 and os.path.exists(summary_file):
            s = json.load(open(summary_file))
            row.update(path=s["exact"]["path"], cells=s["cells"],
                       crosses=s["zone_crosses_interface"],
                       angle_uncertainty_deg=s.get("angle_uncertainty_deg"))
            key = "errors" if s["rheology"] == "quasi-static" else \
                "deviation_from_quasi_static_limit"
            d = s[key]
            for k in ("phi1_deg", "phi2_deg", "refraction_point_over_R",
                      "centre_line_phi1_deg", "centre_line_phi2_deg",
                      "dissipation_relative", "u_l1"):
                v = d.get(k)
                row[k] = "" if v is None else "%.4g" % v
            if not finite_everywhere(s):
                row["outcome"] = "FAIL: non-finite number in summary.json"
            elif s["rheology"] == "nonlocal":
                row["outcome"] = judge_nonlocal(s)
            elif s["rheology"] != "quasi-static":
                row["outcome"] = "converged (mu(I): deviation from the quasi-static limit)"
            else:
                row["outcome"] = judge(s)
        elif rc == 0:
            row["outcome"] = "FAIL: exit 0 without summary.json"
        elif rc in (2, 3):
            msg = [l for l in stderr.splitlines() if l.strip()]
            row["outcome"] = ("stopped (bad input)" if rc == 2 else
                              "stopped (numerical failure)")
            row["message"] = msg[-1][:300] if msg else ""
            if os.path.exists(out):
                row["outcome"] += ", BUT an output directory exists"
        else:
            row["outcome"] = "FAIL: exit %d" % rc
            row["message"] = stderr.strip().splitlines()[-1][:300] if stderr.strip() else ""
        rows.append(row)
        print("%-45s %2d  %-60s %6.1f s  %s" % (
            name, rc, row["outcome"][:60], wall,
            " ".join(f"{k}={row[k]}" for k in ("phi1_deg", "phi2_deg", "dissipation_relative")
                     if row.get(k, "") != "")), flush=True)

fields = ["case", "processes", "exit_code", "outcome", "path", "crosses", "cells",
          "angle_uncertainty_deg",
          "phi1_deg", "phi2_deg", "refraction_point_over_R", "centre_line_phi1_deg",
          "centre_line_phi2_deg", "dissipation_relative", "u_l1", "wall_seconds", "message"]
rev = subprocess.run([exe, "version"], capture_output=True, text=True).stdout.strip()
table = "cases_nonlocal.csv" if "--nonlocal" in sys.argv else "cases.csv"
tmpfile = os.path.join(here, table + ".partial")
with open(tmpfile, "w", newline="") as f:
    f.write("# results/continuum-stress/run.py, revision %s\n" % rev)
    w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow(r)
os.replace(tmpfile, os.path.join(here, table))
failed = [r for r in rows if r["outcome"].startswith(("FAIL", "WRONG")) or "BUT" in r["outcome"]]
print("\n%d cases, %d failed" % (len(rows), len(failed)))
sys.exit(1 if failed else 0)
