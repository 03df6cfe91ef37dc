#!/usr/bin/env python3
"""The DEM refraction sweep of issue 6: split cylinders of systems A
(mu1 = 0, mu2 = 0.5) and C (mu1 = 0.1, mu2 = 0.5) over the interface angle,
run with `shearzone dem`, collected into angles.csv with the ratio
mu_eff2/mu_eff1 that the calibration (results/calibration/mu_eff.csv)
predicts at the inertial number reached in each zone, and the paper's
Fig. 2 (sin phi1 / sin phi2 against alpha).

Each run is a directory runs/NAME (the `shearzone dem` output) with its
parameter file NAME.prm; a run that finished is not run again, one that was
interrupted continues from NAME.checkpoint.

usage (from the repository root):
  results/dem-refraction/run.py [--systems A,C] [--alphas 0,15,30,45,60]
      [--radius 40] [--length 20] [--inertial-number 0.01]
      [--transient 10] [--averaging 40] [--blocks 4] [--threads 1] [--jobs 1]
      [--output results/dem-refraction] [--report]
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "..", "..", "scripts"))
from calibrated_law import friction_law  # noqa: E402

SYSTEMS = {"A": (0.0, 0.5), "C": (0.1, 0.5)}
R_MIN = 5e-4            # m
RATIO = 1.3             # r_max / r_min
DIAMETER = R_MIN * (1 + RATIO)
DENSITY = 2500.0        # kg/m^3
PRESSURE = 100.0        # Pa
KAPPA = 1e4             # k_n / (p d), as the calibration
RESTITUTION = 0.5       # as the calibration
# mean sphere volume of radii uniform in [1, 1.3] r_min, in r_min^3
MEAN_VOLUME = 4.0 / 3.0 * math.pi * (RATIO ** 4 - 1) / (4 * (RATIO - 1))


def parameter_file(system, alpha, a):
    mu1, mu2 = SYSTEMS[system]
    # spheres for radius R at a volume fraction of about 0.6
    n = int(round(0.6 * math.pi * a.radius ** 2 * a.length / MEAN_VOLUME))
    v = 10.0 * a.inertial_number * math.sqrt(PRESSURE / DENSITY)
    t_i = DIAMETER * math.sqrt(DENSITY / PRESSURE)
    # compression (at most 2000 t_i) plus the wall displacement
    end = 2000 * t_i + (a.transient + a.averaging) * DIAMETER / v
    return f"""# Split cylinder, system {system} (mu1 = {mu1}, mu2 = {mu2}), alpha = {alpha}
# (written by results/dem-refraction/run.py)
subsection Particles
  set Number = {n}
  set Minimum radius = {R_MIN}
  set Radius ratio = {RATIO}
  set Density = {DENSITY}
  set Seed = 1
end
subsection Contact
  set Normal law = linear
  set Normal stiffness = {KAPPA * PRESSURE * DIAMETER}
  set Damping = restitution
  set Restitution coefficient = {RESTITUTION}
  set Friction = {mu1}, {mu2}
end
subsection Box
  set Walls = split cylinder
end
subsection Pressure control
  set Pressure = {PRESSURE}
  set Servo rate = {0.1 / t_i}
end
subsection Split cylinder
  set Length = {a.length * R_MIN}
  set Interface angle = {alpha}
  set Interface offset = 0
  set Target inertial number = {a.inertial_number}
  set Transient displacement = {a.transient}
  set Averaging displacement = {a.averaging}
  set Sample interval = 200
  set Kernel width = 1
  set Grid spacing = 0.5
  set Blocks = {a.blocks}
  set Compressed state = {{compressed}}
end
subsection Run
  set End time = {end}
  set Threads = {a.threads}
end
subsection Output
  set Directory = {{directory}}
  set Checkpoint interval = 20000
  set Progress interval = 60
end
"""


def law_at(law, inertial):
    """The calibrated law at an inertial number, NaN where either is
    missing."""
    return law(inertial) if law and inertial else float("nan")


def continuum_prediction(a, name, alpha, mu1, mu2):
    """The continuum solver (quasi-static, the project's defaults) and the
    exact Snell path for the frictions mu1, mu2 at this angle: summary.json
    of `shearzone run` in runs/NAME.continuum (no fields, no image), run
    again only if its frictions or angle changed."""
    d = os.path.join(a.output, "runs", name + ".continuum")
    prm = d + ".prm"
    text = f"""# continuum prediction for the DEM run {name} (written by run.py):
# the calibrated laws at the zone's inertial number
subsection Geometry
  set Radius = 1
  set Interface angle = {alpha}
  set Interface offset = 0
end
subsection Material 1
  set Static friction = {mu1:.6f}
end
subsection Material 2
  set Static friction = {mu2:.6f}
end
subsection Output
  set Directory = {d}
  set Write fields = false
  set Write image = false
end
"""
    summary = os.path.join(d, "summary.json")
    if not (os.path.exists(summary) and os.path.exists(prm)
            and open(prm).read() == text):
        with open(prm, "w") as f:
            f.write(text)
        subprocess.check_call([a.shearzone, "run", prm],
                              stdout=subprocess.DEVNULL)
    return json.load(open(summary))


def zone_friction_away_from_interface(run_dir, s, margin=2.0):
    """The zone's mean local friction per material from the window's mean
    fields (runs/NAME/fields.csv), leaving out the grid nodes within
    `margin` kernel widths of the interface.

    The kernel (a Gaussian of width w cut at 3 w) mixes the stresses of both
    materials at a node near the interface: at a distance s the other side
    holds the fraction Phi(-s/w) of its weight, 16 % at s = w and 2 % at
    s = 2 w. The zone and the wall margin are those of `shearzone dem`
    (shear rate at least half the largest on the interface, here the
    largest at the nodes within w/4 of it; 3 w from the wall). Returns
    (f1, f2); NaN where a material has no such node."""
    params = open(os.path.join(run_dir, "parameters.prm")).read()

    def entry(name):
        for line in params.splitlines():
            t = line.strip()
            if t.startswith("set " + name) and "=" in t:
                return float(t.split("=", 1)[1].split("#")[0])
        raise KeyError(name)

    # lengths in units of R, as the columns of fields.csv
    w = entry("Kernel width") * s["mean_diameter"] / (
        s["R_over_Rmin"] * entry("Minimum radius"))
    alpha = math.radians(s["interface_angle_deg"])
    c = s["interface_offset_over_R"]
    nodes = []
    with open(os.path.join(run_dir, "fields.csv")) as f:
        for r in csv.DictReader(f):
            if r["valid"] != "1" or float(r["friction"]) <= 0.:
                continue
            x, y = float(r["x_over_R"]), float(r["y_over_R"])
            if math.hypot(x, y) > 1. - 3. * w:
                continue
            # signed distance from the interface, < 0 on material 1's side
            # (the side of A = (-R, 0)), as geometry::SplitCylinder
            sd = x * math.cos(alpha) - y * math.sin(alpha) - c
            nodes.append((sd, float(r["shear_rate_ti"]), float(r["friction"])))
    on_interface = [g for sd, g, _ in nodes if abs(sd) < 0.25 * w]
    if not on_interface:
        return float("nan"), float("nan")
    threshold = 0.5 * max(on_interface)
    out = []
    for side in (-1, 1):
        f = [fr for sd, g, fr in nodes
             if g >= threshold and sd * side > margin * w]
        out.append(sum(f) / len(f) if f else float("nan"))
    return tuple(out)


def sin_ratio(r, which):
    """sin phi1 / sin phi2 and its error from the angles' errors."""
    p1, p2 = math.radians(r[which + "phi1_deg"]), math.radians(r[which + "phi2_deg"])
    e1, e2 = math.radians(r[which + "phi1_err"]), math.radians(r[which + "phi2_err"])
    q = math.sin(p1) / math.sin(p2)
    return q, q * math.hypot(e1 / math.tan(p1), e2 / math.tan(p2))


def print_table(rows):
    """The runs as a markdown table (for the README)."""
    print("| system | alpha | phi1 | phi2 | ratio | centre phi1 | centre phi2 "
          "| centre ratio | I_zone | predicted ratio | zone friction 1: all "
          "/ away (calibrated) | zone friction 2: all / away (calibrated) "
          "| steady | wall s |")
    print("|---" * 14 + "|")
    for r in sorted(rows, key=lambda r: (r["system"], r["alpha_deg"])):
        cells = [r["system"], "%g" % r["alpha_deg"]]
        for which in ("", "centre_"):
            cells += ["%.1f +- %.1f" % (r[which + "phi%d_deg" % k],
                                        r[which + "phi%d_err" % k])
                      for k in (1, 2)]
            cells.append("%.2f +- %.2f" % sin_ratio(r, which)
                         if r["alpha_deg"] > 0 else "-")
        cells += ["%.4f" % r["I_zone"], "%.3f" % r["ratio_expected_at_I"]]
        for k in (1, 2):
            cells.append("%.3f +- %.3f / %.3f (%.3f)" % (
                r["zone_friction%d" % k], r["zone_friction%d_err" % k],
                r["zone_friction%d_away" % k],
                r["friction%d_expected_at_zone_I" % k]))
        cells += [str(r["steady"]), "%.0f" % r["wall_seconds"]]
        print("| " + " | ".join(cells) + " |")


def report(a, runs):
    table = "results/calibration/mu_eff.csv"
    rows = []
    for system, alpha, name in runs:
        path = os.path.join(a.output, "runs", name, "summary.json")
        if not os.path.exists(path):
            continue
        s = json.load(open(path))
        mu1, mu2 = SYSTEMS[system]
        l1, l2 = friction_law(table, mu1), friction_law(table, mu2)
        i_zone = s["I_zone"]
        expected = l2(i_zone) / l1(i_zone) if l1 and l2 else float("nan")
        continuum = (continuum_prediction(a, name, alpha, l1(i_zone),
                                          l2(i_zone))
                     if l1 and l2 and a.continuum else None)
        nan = float("nan")
        away = zone_friction_away_from_interface(
            os.path.join(a.output, "runs", name), s)
        rows.append({
            "system": system, "mu1": mu1, "mu2": mu2, "alpha_deg": alpha,
            "phi1_deg": s["phi1_deg"], "phi1_err": s["phi1_deg_err"],
            "phi2_deg": s["phi2_deg"], "phi2_err": s["phi2_deg_err"],
            "R_over_Rmin": s["R_over_Rmin"], "particles": s["spheres"],
            "I_zone": i_zone, "ratio_expected_at_I": expected,
            "centre_phi1_deg": s["centre_line_phi1_deg"],
            "centre_phi1_err": s["centre_line_phi1_deg_err"],
            "centre_phi2_deg": s["centre_line_phi2_deg"],
            "centre_phi2_err": s["centre_line_phi2_deg_err"],
            "zone_friction1": s["zone_friction1"],
            "zone_friction1_err": s["zone_friction1_err"],
            "zone_friction2": s["zone_friction2"],
            "zone_friction2_err": s["zone_friction2_err"],
            "zone_friction1_away": away[0], "zone_friction2_away": away[1],
            "zone_inertial1": s["zone_inertial1"],
            "zone_inertial2": s["zone_inertial2"],
            "friction1_expected_at_zone_I": law_at(l1, s["zone_inertial1"]),
            "friction2_expected_at_zone_I": law_at(l2, s["zone_inertial2"]),
            "steady": s["halves"]["steady"],
            "phi1_halves_sigmas": s["halves"]["phi1_deg_difference_sigmas"],
            "phi2_halves_sigmas": s["halves"]["phi2_deg_difference_sigmas"],
            "wall_seconds": s["wall_seconds"],
            "continuum_phi1_deg": continuum["phi1_deg"] if continuum else nan,
            "continuum_phi2_deg": continuum["phi2_deg"] if continuum else nan,
            "snell_phi1_deg": continuum["exact"]["phi1_deg"] if continuum
            else nan,
            "snell_phi2_deg": continuum["exact"]["phi2_deg"] if continuum
            else nan,
            "revision": s["revision"]})
    keys = ["system", "mu1", "mu2", "alpha_deg", "phi1_deg", "phi1_err",
            "phi2_deg", "phi2_err", "R_over_Rmin", "particles", "I_zone",
            "ratio_expected_at_I", "centre_phi1_deg", "centre_phi1_err",
            "centre_phi2_deg", "centre_phi2_err", "zone_friction1",
            "zone_friction1_err", "zone_friction2", "zone_friction2_err",
            "zone_friction1_away", "zone_friction2_away", "zone_inertial1",
            "zone_inertial2", "friction1_expected_at_zone_I",
            "friction2_expected_at_zone_I", "steady", "phi1_halves_sigmas", "phi2_halves_sigmas",
            "wall_seconds", "continuum_phi1_deg", "continuum_phi2_deg",
            "snell_phi1_deg", "snell_phi2_deg", "revision"]
    with open(os.path.join(a.output, "angles.csv.tmp"), "w") as f:
        w = csv.DictWriter(f, keys)
        w.writeheader()
        w.writerows(rows)
    os.replace(os.path.join(a.output, "angles.csv.tmp"),
               os.path.join(a.output, "angles.csv"))
    print("run.py: %d runs in angles.csv" % len(rows))
    if not rows:
        return
    print_table(rows)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.5))
    for k, (system, colour) in enumerate((("A", "C0"), ("C", "C1"))):
        sel = [r for r in rows if r["system"] == system]
        if not sel:
            continue
        for which, marker, dx in (("", "o", -0.5), ("centre_", "s", 0.5)):
            al, ratio, err = [], [], []
            # at alpha = 0 the zone crosses at normal incidence: phi1 = phi2
            # = 0 and the ratio is 0/0
            for r in (r for r in sel if r["alpha_deg"] > 0):
                q, e = sin_ratio(r, which)
                al.append(r["alpha_deg"] + dx)
                ratio.append(q)
                err.append(e)
            ax.errorbar(al, ratio, yerr=err, fmt=marker, color=colour,
                        capsize=2, label="system %s, %s" % (
                            system, "largest shear rate" if not which
                            else "centre line"))
        ax.plot([r["alpha_deg"] for r in sel if r["alpha_deg"] > 0],
                [r["ratio_expected_at_I"] for r in sel if r["alpha_deg"] > 0],
                "-_", ms=14,
                color=colour,
                label="system %s: mu_eff2/mu_eff1 at I_zone" % system)
        # the ratio of the local frictions measured in the zone itself
        zf = [r for r in sel if r["zone_friction1"] and r["zone_friction2"]
              and r["alpha_deg"] > 0]
        q = [r["zone_friction2"] / r["zone_friction1"] for r in zf]
        e = [qq * math.hypot(r["zone_friction1_err"] / r["zone_friction1"],
                             r["zone_friction2_err"] / r["zone_friction2"])
             for qq, r in zip(q, zf)]
        ax.errorbar([r["alpha_deg"] for r in zf], q, yerr=e, fmt="^",
                    mfc="none", color=colour, capsize=2,
                    label="system %s: zone friction ratio" % system)
        # the local frictions in the zone against the calibrated law at the
        # zone's local inertial number, per material
        for m, marker in ((1, "v"), (2, "^")):
            zm = [r for r in sel if r["zone_friction%d" % m]]
            bx.errorbar([r["alpha_deg"] for r in zm],
                        [r["zone_friction%d" % m] for r in zm],
                        yerr=[r["zone_friction%d_err" % m] for r in zm],
                        fmt=marker, color=colour, capsize=2,
                        label="system %s, material %d (mu = %g)"
                        % (system, m, SYSTEMS[system][m - 1]))
            bx.plot([r["alpha_deg"] + 1. for r in zm],
                    [r["zone_friction%d_away" % m] for r in zm], marker,
                    mfc="none", color=colour, ls="none",
                    label="the same, 2 w or more from the interface"
                    if m == 1 and k == 0 else None)
            bx.plot([r["alpha_deg"] for r in zm],
                    [r["friction%d_expected_at_zone_I" % m] for r in zm],
                    "--_" if m == 1 else "-_", color=colour, lw=1, ms=14)
    ax.set_xlabel("interface angle alpha (deg)")
    ax.set_ylabel("sin phi1 / sin phi2")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    bx.set_xlabel("interface angle alpha (deg)")
    bx.set_ylabel("local friction in the zone")
    bx.set_title("points: measured; lines: calibrated mu(I) at the zone's I",
                 fontsize=9)
    bx.legend(fontsize=7)
    bx.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(a.output, "snell.png"), dpi=120)
    plt.close(fig)

    # phi1 and phi2 against alpha: DEM (both definitions), the continuum
    # solver and the exact Snell path with the calibrated frictions at I_zone
    systems = [x for x in ("A", "C") if any(r["system"] == x for r in rows)]
    fig, axes = plt.subplots(1, len(systems), figsize=(5.5 * len(systems), 4.5),
                             squeeze=False)
    for ax, system in zip(axes[0], systems):
        sel = sorted((r for r in rows if r["system"] == system),
                     key=lambda r: r["alpha_deg"])
        al = [r["alpha_deg"] for r in sel]
        for k, colour in ((1, "C0"), (2, "C3")):
            ax.errorbar([x - 0.6 for x in al],
                        [r["phi%d_deg" % k] for r in sel],
                        yerr=[r["phi%d_err" % k] for r in sel], fmt="o",
                        color=colour, capsize=2,
                        label="DEM phi%d, largest shear rate" % k)
            ax.errorbar([x + 0.6 for x in al],
                        [r["centre_phi%d_deg" % k] for r in sel],
                        yerr=[r["centre_phi%d_err" % k] for r in sel],
                        fmt="s", mfc="none", color=colour, capsize=2,
                        label="DEM phi%d, centre line" % k)
            ax.plot(al, [r["snell_phi%d_deg" % k] for r in sel], "-_",
                    color=colour, lw=1, ms=14,
                    label="Snell phi%d (calibrated, I_zone)" % k)
            ax.plot(al, [r["continuum_phi%d_deg" % k] for r in sel], "x",
                    color="k", ms=5,
                    label="continuum solver" if k == 1 else None)
        ax.set_title("system %s (mu1 = %g, mu2 = %g)" % ((system,) +
                                                         SYSTEMS[system]))
        ax.set_xlabel("interface angle alpha (deg)")
        ax.set_ylabel("angle to the interface normal (deg)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(a.output, "angles.png"), dpi=120)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--systems", default="A,C")
    p.add_argument("--alphas", default="0,15,30,45,60")
    p.add_argument("--radius", type=float, default=40.0,
                   help="R / r_min (about; it follows from the spheres)")
    p.add_argument("--length", type=float, default=20.0, help="L / r_min")
    p.add_argument("--inertial-number", type=float, default=0.01)
    p.add_argument("--transient", type=float, default=10.0,
                   help="wall displacement before averaging, in d")
    p.add_argument("--averaging", type=float, default=40.0,
                   help="wall displacement averaged over, in d")
    p.add_argument("--blocks", type=int, default=4)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--jobs", type=int, default=1,
                   help="runs at once (each with --threads threads)")
    p.add_argument("--output", default="results/dem-refraction")
    p.add_argument("--shearzone", default="build/bin/shearzone")
    p.add_argument("--report", action="store_true",
                   help="only collect the finished runs")
    p.add_argument("--no-continuum", dest="continuum", action="store_false",
                   help="no continuum prediction in the report")
    a = p.parse_args()
    runs = []
    for system in a.systems.split(","):
        for alpha in (float(x) for x in a.alphas.split(",")):
            runs.append((system, alpha, "%s_alpha%g_R%g_I%g" % (
                system, alpha, a.radius, a.inertial_number)))
    os.makedirs(os.path.join(a.output, "runs"), exist_ok=True)
    if not a.report:
        todo = []
        for k, (system, alpha, name) in enumerate(runs):
            d = os.path.join(a.output, "runs", name)
            if os.path.exists(os.path.join(d, "summary.json")):
                print("run.py: %s finished before" % name)
                continue
            # one compression per system and size, shared by its angles and
            # inertial numbers
            compressed = os.path.join(a.output, "runs", "%s_R%g_L%g.compressed"
                                      % (system, a.radius, a.length))
            text = parameter_file(system, alpha, a).replace(
                "{directory}", d).replace("{compressed}", compressed)
            if os.path.exists(d + ".checkpoint"):
                text += ("subsection Output\n  set Restart file = %s\nend\n"
                         % (d + ".checkpoint"))
            prm = d + ".prm"
            with open(prm, "w") as f:
                f.write(text)
            todo.append((k, name, prm))
        running, failed = [], []
        while todo or running:
            while todo and len(running) < a.jobs:
                k, name, prm = todo.pop(0)
                print("run.py: [%d/%d] %s" % (k + 1, len(runs), name),
                      flush=True)
                log = open(os.path.join(a.output, "runs", name + ".log"), "a")
                running.append((name, log, subprocess.Popen(
                    [a.shearzone, "dem", prm], stdout=log,
                    stderr=subprocess.STDOUT)))
            name, log, proc = running[0]
            for r in running:
                if r[2].poll() is not None:
                    name, log, proc = r
                    break
            else:
                try:
                    proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    continue
            running.remove((name, log, proc))
            log.close()
            if proc.returncode != 0:
                print("run.py: %s failed with exit code %d (runs/%s.log)"
                      % (name, proc.returncode, name), flush=True)
                failed.append(name)
            else:
                print("run.py: %s finished" % name, flush=True)
        if failed:
            sys.exit(1)
    report(a, runs)


if __name__ == "__main__":
    main()
