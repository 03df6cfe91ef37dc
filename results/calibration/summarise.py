#!/usr/bin/env python3
"""Print the markdown tables of results/calibration/README.md from the
campaign's points.csv, mu_eff.csv and checks.csv.

usage: results/calibration/summarise.py [DIR]
"""
import csv
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "..", "..", "scripts"))
from calibrated_law import friction_law  # noqa: E402


def rows(path):
    return list(csv.DictReader(open(path))) if os.path.exists(path) else []


def main(d):
    pts = rows(os.path.join(d, "points.csv"))
    frictions = sorted({float(r["mu"]) for r in pts})
    inertial = sorted({float(r["I_imposed"]) for r in pts})
    print("mu_eff +- standard error (N = 2000, kappa = 1e4); -: not in the campaign\n")
    print("| mu | " + " | ".join("I = %g" % i for i in inertial) + " |")
    print("|---|" + "---|" * len(inertial))
    for mu in frictions:
        cells = []
        for i in inertial:
            r = [x for x in pts if float(x["mu"]) == mu
                 and float(x["I_imposed"]) == i]
            cells.append("%.4f +- %.4f" % (float(r[0]["mu_eff"]),
                                           float(r[0]["mu_eff_err"]))
                         if r else "-")
        print("| %g | %s |" % (mu, " | ".join(cells)))
    tab = rows(os.path.join(d, "mu_eff.csv"))
    print("\nquasi-static mu_eff and the fits (chi^2 with points - 3 degrees "
          "of freedom)\n")
    print("| mu | points | mu_eff | form | mu(I): mu_s, mu_2, I_0 | chi2 | "
          "power law: mu_0, a, b | chi2 |")
    print("|---|---|---|---|---|---|---|---|")
    for r in tab:
        f = {k: float(v) for k, v in r.items()
             if k not in ("mu_eff_form",)}
        print("| %g | %d | %.4f +- %.4f | %s | %.3f, %.3f, %.3g +- %.2g | "
              "%.2g | %.3f, %.3f, %.2f +- %.2f | %.2g |" % (
                  f["mu"], f["points"], f["mu_eff"], f["mu_eff_err"],
                  r["mu_eff_form"], f["mu_s"], f["mu_2"], f["I_0"],
                  f["I_0_err"], f["chi2_mu_i"], f["power_mu_0"],
                  f["power_a"], f["power_b"], f["power_b_err"],
                  f["chi2_power"]))
    # the refraction ratio the calibrated laws predict, against I
    def law(mu):
        return friction_law(os.path.join(d, "mu_eff.csv"), mu)
    grid = [0.0, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1]
    lines = []
    for name, (m1, m2) in (("A", (0.0, 0.5)), ("C", (0.1, 0.5))):
        l1, l2 = law(m1), law(m2)
        if l1 and l2:
            lines.append("| %s (mu %g / %g) | %s |" % (
                name, m1, m2, " | ".join("%.3f" % (l2(i) / l1(i))
                                         for i in grid)))
    if lines:
        print("\nrefraction ratio mu_eff2 / mu_eff1 of the calibrated laws "
              "(each material's form of mu_eff.csv)\n")
        print("| system | " + " | ".join("I = %g" % i for i in grid) + " |")
        print("|---|" + "---|" * len(grid))
        print("\n".join(lines))
    chk = rows(os.path.join(d, "checks.csv"))
    if chk:
        print("\nchecks against the reference point of the same mu and I\n")
        print("| mu | I | N | kappa | mu_eff | reference | difference / "
              "combined error |")
        print("|---|---|---|---|---|---|---|")
        for r in chk:
            print("| %s | %s | %s | %g | %.4f +- %.4f | %s | %s |" % (
                r["mu"], r["I_imposed"], r["N"], float(r["kappa"]),
                float(r["mu_eff"]), float(r["mu_eff_err"]),
                r["mu_eff_reference"], r["difference_in_errors"]))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/calibration")
