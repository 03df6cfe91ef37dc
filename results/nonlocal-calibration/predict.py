#!/usr/bin/env python3
"""The nonlocal model with the fitted amplitudes (amplitudes.csv) against
the DEM runs it did not see: systems A and C at alpha = 15, 30, 45, 60
(R = 40 r_min, I = 0.03, the refraction campaign's Runs 1), beside the
local mu(I) model of the campaign's report. Per run: the centre line's
and the largest shear rate's sin-ratios, the angles, the zone widths at
the stations (mean relative difference from the DEM's). Writes
predictions.csv and prints the table.

Usage (repository root, after fit.py): results/nonlocal-calibration/predict.py
    [--binary build/bin/shearzone] [--output output/nonlocal-calibration]
"""
import argparse, csv, json, math, os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fit import CAMPAIGN, atomic_csv, solve, widths  # noqa: E402

RUNS = ["%s_alpha%d_R40_L20_I0.03" % (s, a) for s in "AC" for a in (15, 30, 45, 60)]
MATERIALS = {"A": ("mu = 0", "mu = 0.5"), "C": ("mu = 0.1", "mu = 0.5")}


def amplitudes(path):
    """Per material the inverse-variance mean of its fitted A over runs."""
    acc = {}
    for row in csv.DictReader(open(path)):
        w = 1. / float(row["A_err"]) ** 2
        s = acc.setdefault(row["material"], [0., 0., []])
        s[0] += w * float(row["A"])
        s[1] += w
        s[2].append(float(row["A"]))
    return {m: (s[0] / s[1], 1. / math.sqrt(s[1]), s[2]) for m, s in acc.items()}


def sin_ratio(p1, p2):
    return math.sin(math.radians(p1)) / math.sin(math.radians(p2))


def mean_rel(model, dem):
    d = [model[m][k] / dem[m][k] - 1. for m in dem for k in range(len(dem[m]))
         if model[m][k] and dem[m][k]]
    return sum(d) / len(d) if d else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", default="build/bin/shearzone")
    ap.add_argument("--output", default="output/nonlocal-calibration")
    a = ap.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    amp = amplitudes(os.path.join(here, "amplitudes.csv"))
    for m, (A, e, each) in sorted(amp.items()):
        print("%s: A = %.3f +- %.3f (from %s)" % (m, A, e, ", ".join("%.3f" % x for x in each)))
    report = json.load(open(os.path.join(CAMPAIGN, "report", "report.json")))
    dem = {r["name"]: r for r in report["runs"]}
    rows = []
    for run in RUNS:
        r = dem[run]
        m1, m2 = MATERIALS[run[0]]
        prm = os.path.join(CAMPAIGN, "runs", run + ".mu(I).prm")
        s = solve(a.binary, prm, os.path.join(a.output, run + "_predicted"),
                  amp[m1][0], amp[m2][0])
        local = r["models"]["mu(I)"]
        dw = widths(r)
        row = {
            "run": run, "A1": amp[m1][0], "A2": amp[m2][0],
            "dem_centre_sin_ratio": r["centre_sin_ratio"],
            "dem_centre_sin_ratio_err": r["centre_sin_ratio_err"],
            "nonlocal_centre_sin_ratio": sin_ratio(s["centre_line_phi1_deg"],
                                                   s["centre_line_phi2_deg"]),
            "mu_I_centre_sin_ratio": local["centre_sin_ratio"],
            "dem_largest_sin_ratio": r["largest_sin_ratio"],
            "dem_largest_sin_ratio_err": r["largest_sin_ratio_err"],
            "nonlocal_largest_sin_ratio": sin_ratio(s["largest_shear_rate_phi1_deg"],
                                                    s["largest_shear_rate_phi2_deg"]),
            "mu_I_largest_sin_ratio": local["largest_sin_ratio"],
            "dem_centre_phi1_deg": r["centre_phi1_deg"],
            "dem_centre_phi2_deg": r["centre_phi2_deg"],
            "nonlocal_centre_phi1_deg": s["centre_line_phi1_deg"],
            "nonlocal_centre_phi2_deg": s["centre_line_phi2_deg"],
            "nonlocal_width_rel_diff": mean_rel(widths(s), dw),
            "mu_I_width_rel_diff": mean_rel(
                {m: [x["width"] for x in local["zone_width_over_d"][m]] for m in dw}, dw)}
        rows.append(row)
        sig = lambda k: (row["nonlocal_" + k] - row["dem_" + k]) / row["dem_" + k + "_err"]
        print("%-24s centre ratio DEM %.3f +- %.3f, nonlocal %.3f (%+.1f sigma), mu(I) %.3f; "
              "largest-rate ratio DEM %.3f +- %.3f, nonlocal %.3f (%+.1f sigma), mu(I) %.3f; "
              "widths nonlocal %+.1f %%, mu(I) %+.1f %%" % (
                  run, row["dem_centre_sin_ratio"], row["dem_centre_sin_ratio_err"],
                  row["nonlocal_centre_sin_ratio"], sig("centre_sin_ratio"),
                  row["mu_I_centre_sin_ratio"], row["dem_largest_sin_ratio"],
                  row["dem_largest_sin_ratio_err"], row["nonlocal_largest_sin_ratio"],
                  sig("largest_sin_ratio"), row["mu_I_largest_sin_ratio"],
                  100 * row["nonlocal_width_rel_diff"], 100 * row["mu_I_width_rel_diff"]),
              flush=True)
    atomic_csv(os.path.join(here, "predictions.csv"), rows)
    print("wrote", os.path.join(here, "predictions.csv"))


if __name__ == "__main__":
    main()
