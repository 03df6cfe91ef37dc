#!/usr/bin/env python3
"""The command line end to end: every sub-command's --help and usage
errors, --version, --set on run and dem (recorded in parameters.prm),
range errors that name the entry, numerical and output failures with their
exit codes, no staged directory left by refused input, the files a run
writes (log.txt, PNG and HDF5 signatures), and `calibrate --evaluate`
against the table's own columns.

usage: test_command_line.py SHEARZONE SOURCE_DIR WORK_DIR
"""
import csv
import json
import os
import re
import shutil
import subprocess
import sys

SHEARZONE, SOURCE, WORK = sys.argv[1:4]
FAILURES = []
PNG = b"\x89PNG\r\n\x1a\n"
HDF5 = b"\x89HDF\r\n\x1a\n"


def run(*args, cwd=None):
    """The command's exit code and its stdout + stderr."""
    p = subprocess.run([SHEARZONE, *args], cwd=cwd or WORK,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True, timeout=600)
    return p.returncode, p.stdout


def check(ok, what, output=""):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        FAILURES.append(what)
        if output:
            print("     output: " + output[-2000:].replace("\n", "\n     "))


def expect(args, code, *needles, absent=()):
    rc, out = run(*args)
    check(rc == code, f"{' '.join(args)}: exit {rc}, expected {code}", out)
    for n in needles:
        check(n in out, f"{' '.join(args)}: says {n!r}", out)
    for n in absent:
        check(n not in out, f"{' '.join(args)}: does not say {n!r}", out)
    return out


def starts_with(path, magic):
    try:
        with open(path, "rb") as f:
            return f.read(len(magic)) == magic
    except OSError:
        return False


def prm(name):
    return os.path.join(SOURCE, name)


shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)

# --help exits 0, an unknown option or an extra argument exits 2 with the
# usage, for every command
for cmd in (["run"], ["study", "refinement"], ["bench", "continuum"],
            ["bench", "dem"], ["dem"], ["calibrate"]):
    expect([*cmd, "--help"], 0, "Usage:")
    expect([*cmd, "--no-such-option"], 2, "Usage: shearzone " + " ".join(cmd),
           "--help")
expect(["run", "a.prm", "b.prm"], 2, "b.prm", "Usage: shearzone run")
expect(["dem", "a.prm", "b.prm"], 2, "b.prm", "Usage: shearzone dem")
expect(["run"], 2, "FILE is required")
expect([], 2, "Usage: shearzone")
expect(["no-such-command"], 2, "Usage: shearzone")
expect(["bench", "dem", "--steps", "many"], 2, "--steps")
out = expect(["--version"], 0)
check(re.fullmatch(r"[0-9a-f]{12}(-dirty)?\n|unknown\n", out) is not None,
      "--version prints the revision", out)
expect(["run", "--help"], 0, "set Static friction", "Exit codes")

# bad input: exit 2, the entry, the value and the range named; nothing
# written, no staged directory left
default = prm("continuum/scenes/default.prm")
out_dir = os.path.join(WORK, "refused")
expect(["run", default, "--set", f"Output/Directory={out_dir}",
        "--set", "Material 1/Static friction=1e300"], 2,
       "'Static friction' in subsection 'Material 1' has the value 1e+300",
       "(0, 10]")
expect(["run", default, "--set", "Material 1/Static frictio=1"], 2,
       "--set 'Material 1/Static frictio=1'", "no such entry")
expect(["run", default, "--set", "Geometry/Interface angle=abc"], 2,
       "the value 'abc' is not allowed")
expect(["run", "no-such-file.prm"], 2, "Cannot open the parameter file")
check(not os.path.exists(out_dir) and not os.path.exists(out_dir + ".partial"),
      "refused input leaves no directory")

# a run with --set: the override is used and recorded; the files are there
a45 = os.path.join(WORK, "a45")
out = expect(["run", default, "--set", "Geometry/Interface angle=45",
              "--set", f"Output/Directory={a45}"], 0, "alpha = 45 deg",
             absent=("TimerOutput",))
with open(os.path.join(a45, "parameters.prm")) as f:
    check(re.search(r"set Interface angle\s*=\s*45\b", f.read()) is not None,
          "parameters.prm records --set")
with open(os.path.join(a45, "summary.json")) as f:
    s = json.load(f)
check(abs(s["exact"]["phi1_deg"] - s["phi1_deg"]) < 0.1,
      "the --set scene's phi1 is near its exact value")
with open(os.path.join(a45, "log.txt")) as f:
    log = f.read()
check("alpha = 45 deg" in log and "wall time" in log,
      "log.txt holds what the terminal showed, to the last line", log)
check(starts_with(os.path.join(a45, "shear_rate.png"), PNG),
      "shear_rate.png is a PNG")

# numerical failure: exit 3, the diagnostic alone (no TimerOutput warning
# about an uncaught exception), no result
failed = os.path.join(WORK, "newton-failure")
expect(["run", default, "--set", "Nonlinear solver/Maximum Newton iterations=2",
        "--set", f"Output/Directory={failed}"], 3,
       "numerical failure, no result written",
       absent=("TimerOutput", "uncaught", "exception is"))
check(not os.path.exists(failed) and not os.path.exists(failed + ".partial"),
      "a numerical failure writes no result")
# output failure: exit 4
expect(["run", default, "--set", "Output/Directory=/proc/shearzone-test",
        "--set", "Mesh refinement/Adaptive cycles=0"], 4,
       "the output could not be written")

# dem with --set: the override used and recorded, the outputs there
dem_dir = os.path.join(WORK, "dem-short")
expect(["dem", prm("tests/prm/dem_short.prm"), "--set", "Run/End time=5e-5",
        "--set", f"Output/Directory={dem_dir}"], 0, "dem: done")
with open(os.path.join(dem_dir, "parameters.prm")) as f:
    check(re.search(r"set End time\s*=\s*5e-5", f.read()) is not None,
          "dem's parameters.prm records --set")
with open(os.path.join(dem_dir, "timeseries.csv")) as f:
    rows = list(csv.reader(f))
check(len(rows) >= 3 and rows[0][0] == "step" or rows[0][0] == "time",
      "timeseries.csv has a header and rows", str(rows[:2]))
snapshots = [n for n in os.listdir(dem_dir) if n.endswith(".h5")]
check(len(snapshots) > 0 and all(starts_with(os.path.join(dem_dir, n), HDF5)
                                 for n in snapshots), "snapshots are HDF5")
check(os.path.exists(os.path.join(dem_dir, "log.txt")), "dem writes log.txt")
# a refused DEM input leaves no staged directory
dem_bad = os.path.join(WORK, "dem-refused")
expect(["dem", prm("tests/prm/dem_short.prm"), "--set", "Run/Time step=-1",
        "--set", f"Output/Directory={dem_bad}"], 2, "Time step")
expect(["dem", prm("tests/prm/dem_cylinder_tiny.prm"),
        "--set", "Output/Restart file=no-such-checkpoint",
        "--set", f"Output/Directory={dem_bad}"], 2, "no-such-checkpoint")
check(not os.path.exists(dem_bad) and not os.path.exists(dem_bad + ".partial"),
      "refused DEM input leaves no directory")

# calibrate --evaluate: the adopted law at I, from the table's own columns;
# stdout is the CSV table alone
rc = subprocess.run([SHEARZONE, "calibrate", "--evaluate",
                     prm("results/calibration/mu_eff.csv"), "--mu", "0.5",
                     "--inertial-number", "0,0.01"], stdout=subprocess.PIPE,
                    stderr=subprocess.DEVNULL, text=True)
check(rc.returncode == 0 and rc.stdout.startswith("mu,inertial_number,")
      and len(rc.stdout.splitlines()) == 3, "--evaluate's stdout is a CSV "
      "table", rc.stdout)
table = prm("results/calibration/mu_eff.csv")
with open(table) as f:
    row = next(r for r in csv.DictReader(f) if float(r["mu"]) == 0.)
check(row["mu_eff_form"] == "power law", "mu = 0 is a power-law material")
expected = (float(row["power_mu_0"]) + float(row["power_a"])
            * 0.01 ** float(row["power_b"]))
out = expect(["calibrate", "--evaluate", table, "--mu", "0",
              "--inertial-number", "0.01"], 0, "power law")
def evaluated(out):
    """The CSV table of --evaluate's output (the line naming the law is on
    stderr, merged here)."""
    lines = out.splitlines()
    start = next(k for k, l in enumerate(lines) if l.startswith("mu,"))
    return list(csv.DictReader(lines[start:]))


got = evaluated(out)[0]
check(abs(float(got["mu_eff"]) - expected) < 1e-4,
      f"--evaluate gives mu_0 + a I^b = {expected:.6f} ({got['mu_eff']})")
check(0. < float(got["standard_error"]) < 0.01,
      "--evaluate gives a standard error", out)
out = expect(["calibrate", "--evaluate", table, "--mu", "0",
              "--inertial-number", "0"], 0)
got = evaluated(out)[0]
check(abs(float(got["mu_eff"]) - float(row["mu_eff"])) < 1e-9
      and abs(float(got["standard_error"]) - float(row["mu_eff_err"])) < 1e-9,
      "--evaluate at I = 0 is the quasi-static mu_eff and its error")
expect(["calibrate", "--evaluate", table, "--mu", "0.33",
        "--inertial-number", "0.01"], 2, "mu = 0.33", "it has mu = 0")
expect(["calibrate", "--evaluate", table, "--mu", "0",
        "--inertial-number", "-1"], 2, "--inertial-number")
expect(["calibrate", "--evaluate", table, "--inertial-number", "0.1"], 2,
       "--mu")
expect(["calibrate", "--mu", "0"], 2, "--evaluate")

# a refinement study writes one row per cycle and its PNG
study = os.path.join(WORK, "study-short")
expect(["study", "refinement", prm("tests/prm/study_short.prm"),
        "--set", f"Output/Directory={study}"], 0, "refinement study")
with open(os.path.join(study, "refinement.csv")) as f:
    check(sum(1 for l in f if l[:1].isdigit()) == 3,
          "refinement.csv: one row per cycle")
check(starts_with(os.path.join(study, "refinement.png"), PNG),
      "refinement.png is a PNG")

if FAILURES:
    print(f"{len(FAILURES)} check(s) failed:\n  " + "\n  ".join(FAILURES))
    sys.exit(1)
print("all command-line checks passed")
