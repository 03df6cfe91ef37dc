#!/usr/bin/env python3
"""The nonlocal amplitude A of each material fitted to the DEM's zone
widths of the alpha = 0 split-cylinder runs of the refraction campaign
(each material holds one half of the zone there; those runs are not among
the ones the model predicts, alpha = 15 to 60).

For each run, `shearzone run` of the run's own mu(I) parameter file
(results/validation/refraction/runs/<run>.mu(I).prm: its R, V, p, d, rho
and calibrated laws) with Rheology/Model = nonlocal and both amplitudes
equal to each A of a grid; per station of each material the A at which
the model's width equals the DEM's (linear interpolation in A), then a
second pass with each material at its own A to check that the other
half's amplitude does not move it. Writes amplitudes.csv (per material
and run: A, its standard error over the stations, the stations' A) and
widths.csv (every solve's widths), and prints the tables.

Usage (repository root): results/nonlocal-calibration/fit.py
    [--binary build/bin/shearzone] [--output output/nonlocal-calibration]
"""
import argparse, csv, json, math, os, subprocess, sys, tempfile

RUNS = {"A_alpha0_R40_L20_I0.03": ("mu = 0", "mu = 0.5"),
        "C_alpha0_R40_L20_I0.03": ("mu = 0.1", "mu = 0.5")}
GRID = [0.3, 0.4, 0.5, 0.6, 0.7, 0.8]
CAMPAIGN = "results/validation/refraction"


def widths(summary):
    w = summary["zone_width_over_d"]
    return {m: [x["width"] for x in w[m]] for m in ("material1", "material2")}


def solve(binary, prm, out, a1, a2):
    cmd = [binary, "run", prm, "--set", "Rheology/Model=nonlocal",
           "--set", "Material 1/Nonlocal amplitude=%g" % a1,
           "--set", "Material 2/Nonlocal amplitude=%g" % a2,
           "--set", "Output/Directory=" + out,
           "--set", "Mesh refinement/Adaptive cycles=3",
           "--set", "Mesh refinement/Maximum cycles=3"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), (r.stdout + r.stderr)[-2000:]))
    return json.load(open(os.path.join(out, "summary.json")))


def crossing(grid, values, target):
    """A where the piecewise linear values(A) reach target (None outside)."""
    for (a0, v0), (a1, v1) in zip(zip(grid, values), zip(grid[1:], values[1:])):
        if (v0 - target) * (v1 - target) <= 0 and v1 != v0:
            return a0 + (target - v0) * (a1 - a0) / (v1 - v0)
    return None


def atomic_csv(path, rows):
    with tempfile.NamedTemporaryFile("w", dir=os.path.dirname(path), delete=False,
                                     newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    os.replace(f.name, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", default="build/bin/shearzone")
    ap.add_argument("--output", default="output/nonlocal-calibration")
    a = ap.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    report = json.load(open(os.path.join(CAMPAIGN, "report", "report.json")))
    dem = {r["name"]: r for r in report["runs"]}
    width_rows, amp_rows = [], []
    for run, materials in RUNS.items():
        prm = os.path.join(CAMPAIGN, "runs", run + ".mu(I).prm")
        target = widths(dem[run])
        curves = {m: [] for m in target}
        for A in GRID:
            s = solve(a.binary, prm, os.path.join(a.output, "%s_A%g" % (run, A)), A, A)
            w = widths(s)
            for m in w:
                curves[m].append(w[m])
            width_rows.append({"run": run, "A1": A, "A2": A, "pass": 1,
                               **{"%s_%d" % (m, k): w[m][k] for m in w
                                  for k in range(len(w[m]))}})
            print("%s A = %.2f: widths %s / %s d (DEM %s / %s)" % (
                run, A, ["%.2f" % x for x in w["material1"]],
                ["%.2f" % x for x in w["material2"]],
                ["%.2f" % x for x in target["material1"]],
                ["%.2f" % x for x in target["material2"]]), flush=True)
        fitted = {}
        for i, m in enumerate(("material1", "material2")):
            per_station = [crossing(GRID, [c[k] for c in curves[m]], target[m][k])
                           for k in range(len(target[m]))]
            ok = [x for x in per_station if x is not None]
            mean = sum(ok) / len(ok) if ok else float("nan")
            se = (math.sqrt(sum((x - mean) ** 2 for x in ok) / (len(ok) - 1) / len(ok))
                  if len(ok) > 1 else float("nan"))
            fitted[m] = (mean, se, per_station)
        # the second pass: each material at its own A
        A1, A2 = fitted["material1"][0], fitted["material2"][0]
        s = solve(a.binary, prm, os.path.join(a.output, "%s_fit" % run), A1, A2)
        w = widths(s)
        width_rows.append({"run": run, "A1": A1, "A2": A2, "pass": 2,
                           **{"%s_%d" % (m, k): w[m][k] for m in w
                              for k in range(len(w[m]))}})
        for i, m in enumerate(("material1", "material2")):
            mean, se, per_station = fitted[m]
            rel = [w[m][k] / target[m][k] - 1. for k in range(len(target[m]))]
            amp_rows.append({"run": run, "material": materials[i], "A": mean,
                             "A_err": se,
                             "A_stations": " ".join("%.4f" % x if x is not None
                                                    else "nan" for x in per_station),
                             "width_rel_diff_at_fit": " ".join("%+.4f" % x for x in rel)})
            print("%s %s (%s): A = %.3f +- %.3f (stations %s); widths at the "
                  "fit %s of the DEM's" % (run, m, materials[i], mean, se,
                                           amp_rows[-1]["A_stations"],
                                           amp_rows[-1]["width_rel_diff_at_fit"]))
    atomic_csv(os.path.join(here, "widths.csv"), width_rows)
    atomic_csv(os.path.join(here, "amplitudes.csv"), amp_rows)
    print("wrote", os.path.join(here, "amplitudes.csv"), "and widths.csv")


if __name__ == "__main__":
    main()
