#!/usr/bin/python3
"""Native against LAMMPS for the small split cylinder: the table of
results/dem-lammps-split-cylinder/README.md.

    compare.py NATIVE_DIR LAMMPS_1_DIR LAMMPS_2_DIR

Each quantity is the whole window's value with the standard error of the
block means (the errors of summary.json; sigma_rr / p and I_zone from the
blocks of timeseries.csv and angles.csv, measured as the run measures
them), and each LAMMPS run is compared with the native one in combined
standard errors, z = |a - b| / sqrt(e_a^2 + e_b^2); "agrees" is z < 3.
Prints the Markdown table and exits with 1 if a comparison fails.
"""
import csv
import json
import math
import sys


def block_mean(values):
    n = len(values)
    m = sum(values) / n
    if n < 2:
        return m, float("nan")
    s = sum((v - m) ** 2 for v in values)
    return m, math.sqrt(s / (n - 1) / n)


def measure(directory):
    with open(directory + "/summary.json") as f:
        s = json.load(f)
    with open(directory + "/parameters.prm") as f:
        prm = f.read()

    def entry(name):
        for line in prm.splitlines():
            words = line.split("=", 1)
            if len(words) == 2 and words[0].strip() == "set " + name:
                return float(words[1].split("#")[0])
        raise KeyError(name)

    transient = entry("Transient displacement")
    averaging = entry("Averaging displacement")
    blocks = int(entry("Blocks"))
    rho = entry("Density")
    d = s["mean_diameter"]
    # sigma_rr / p over the window's rows of the series, in its blocks
    rows = []
    with open(directory + "/timeseries.csv") as f:
        for r in csv.DictReader(f):
            x = float(r["wall_displacement_over_d"])
            if r["phase"] == "shear" and x >= transient:
                rows.append((x, float(r["sigma_rr_over_p"])))
    sums = [[] for _ in range(blocks)]
    for x, v in rows:
        b = min(blocks - 1, int(blocks * (x - transient) / averaging))
        sums[b].append(v)
    _, sigma_err = block_mean([sum(b) / len(b) for b in sums if b])
    # I_zone of each block: its largest shear rate on the interface and
    # the normal stress at its refraction point (the summary's rule)
    p = entry("Pressure")
    i_blocks = []
    with open(directory + "/angles.csv") as f:
        for r in csv.DictReader(f):
            if r["window"].startswith("block"):
                sn = float(r["normal_stress_over_p"]) * p
                if not (sn > 0.0):
                    sn = p
                i_blocks.append(float(r["max_shear_rate"]) * d / math.sqrt(sn / rho))
    _, i_err = block_mean(i_blocks)
    q = {
        "sigma_rr / p": (s["sigma_rr_over_p"], sigma_err),
        "zone friction 1": (s["zone_friction1"], s["zone_friction1_err"]),
        "zone friction 2": (s["zone_friction2"], s["zone_friction2_err"]),
        "I_zone": (s["I_zone"], i_err),
        "centre-line phi1 (deg)": (s["centre_line_phi1_deg"], s["centre_line_phi1_deg_err"]),
        "centre-line phi2 (deg)": (s["centre_line_phi2_deg"], s["centre_line_phi2_deg_err"]),
        "phi1 (deg)": (s["phi1_deg"], s["phi1_deg_err"]),
        "phi2 (deg)": (s["phi2_deg"], s["phi2_deg_err"]),
    }
    return s, q


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    names = ["native", "LAMMPS, 1 process", "LAMMPS, 2 processes"]
    runs = [measure(d) for d in sys.argv[1:]]
    # the refraction-point angles are reported, not part of the test (the
    # issue names the centre line)
    tested = ["sigma_rr / p", "zone friction 1", "zone friction 2", "I_zone",
              "centre-line phi1 (deg)", "centre-line phi2 (deg)"]
    print("| quantity | " + " | ".join(names) + " | z (1 proc) | z (2 procs) |")
    print("|---|" + "---|" * (len(names) + 2))
    ok = True
    for key in runs[0][1]:
        cells = ["%.5g +- %.2g" % r[1][key] for r in runs]
        a, ea = runs[0][1][key]
        zs = []
        for r in runs[1:]:
            b, eb = r[1][key]
            z = abs(a - b) / math.sqrt(ea * ea + eb * eb)
            zs.append(z)
            if key in tested and not z < 3.0:
                ok = False
        mark = "" if key in tested else " (reported)"
        print("| %s%s | %s | %s |" % (key, mark, " | ".join(cells),
                                       " | ".join("%.2f" % z for z in zs)))
    print()
    print("| run | steps | wall s | particle-steps/s | processes | revision |")
    print("|---|---|---|---|---|---|")
    for n, (s, _) in zip(names, runs):
        print("| %s | %d | %.0f | %.3g | %d | %s |" % (
            n, s["steps"], s["wall_seconds"], s["particle_steps_per_second"],
            s["processes"], s["revision"]))
    print()
    print("all tested quantities within 3 combined standard errors: " +
          ("yes" if ok else "NO"))
    sys.exit(0 if ok else 1)


main()
