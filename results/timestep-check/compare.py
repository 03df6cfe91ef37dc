#!/usr/bin/env python3
"""mu_eff at t_c/25 (this directory's points) against t_c/50 (the same
points of results/calibration: same seed, N, kappa; only the time step
differs), in combined standard errors. Writes compare.csv and prints it.

usage: /usr/bin/python3 results/timestep-check/compare.py
"""
import csv
import json
import math
import os

here = os.path.dirname(os.path.abspath(__file__))
base = os.path.join(here, "..", "calibration", "points")
rows = []
for name in sorted(os.listdir(os.path.join(here, "points"))):
    f = os.path.join(here, "points", name, "result.json")
    g = os.path.join(base, name, "result.json")
    if not (os.path.isfile(f) and os.path.isfile(g)):
        continue
    a, b = json.load(open(f)), json.load(open(g))
    ra, rb = a["result"], b["result"]
    diff = ra["mu_eff"] - rb["mu_eff"]
    err = math.hypot(ra["mu_eff_error"], rb["mu_eff_error"])
    rows.append({
        "point": name,
        "time_step_tc": a["parameters"]["time_step"],
        "reference_time_step_tc": b["parameters"]["time_step"],
        "mu_eff": ra["mu_eff"], "mu_eff_err": ra["mu_eff_error"],
        "reference_mu_eff": rb["mu_eff"], "reference_mu_eff_err": rb["mu_eff_error"],
        "difference": diff, "difference_sigmas": diff / err,
        "volume_fraction": ra["volume_fraction"],
        "reference_volume_fraction": rb["volume_fraction"],
        "I": ra["inertial_number"], "reference_I": rb["inertial_number"],
        "wall_seconds": ra["wall_seconds"],
        "reference_wall_seconds": rb["wall_seconds"],
    })
if not rows:
    raise SystemExit("no finished point has a reference in results/calibration")
tmp = os.path.join(here, "compare.csv.tmp")
with open(tmp, "w", newline="") as out:
    w = csv.DictWriter(out, fieldnames=list(rows[0]))
    w.writeheader()
    for r in rows:
        w.writerow(r)
os.replace(tmp, os.path.join(here, "compare.csv"))
for r in rows:
    print("%-30s mu_eff %.4f +- %.4f (t_c/%g) against %.4f +- %.4f (t_c/%g): "
          "%+.4f, %+.1f sigma; phi %.4f against %.4f"
          % (r["point"], r["mu_eff"], r["mu_eff_err"], 1 / r["time_step_tc"],
             r["reference_mu_eff"], r["reference_mu_eff_err"],
             1 / r["reference_time_step_tc"], r["difference"],
             r["difference_sigmas"], r["volume_fraction"],
             r["reference_volume_fraction"]))
