#!/usr/bin/env python3
"""`shearzone validate` end to end on results/validation/tiny.prm.

usage: test_campaign.py SHEARZONE SOURCE_DIR WORK_DIR {bad-input|full|interruption}

  bad-input     bad campaign files exit 2 naming the entry, before any run;
                --plan computes nothing
  full          the campaign from nothing: report.json with the keys scripts
                rely on, the page's files; run again, nothing is repeated
  interruption  the campaign stopped (SIGINT) during a DEM run and started
                again: the interrupted run continues from its checkpoint and
                report.json equals the uninterrupted campaign's (WORK_DIR/full,
                the `full` step's) but for timings and paths
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import time

SHEARZONE, SOURCE, WORK, STEP = sys.argv[1:5]
CAMPAIGN = os.path.join(SOURCE, "results", "validation", "tiny.prm")
TABLE = os.path.join(SOURCE, "results", "calibration", "mu_eff.csv")
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)


def validate(directory, *args, sets=()):
    cmd = [SHEARZONE, "validate", CAMPAIGN,
           "--set", "Campaign/Directory=" + directory,
           "--set", "Calibration/Table=" + TABLE]
    for s in sets:
        cmd += ["--set", s]
    return subprocess.run(cmd + list(args), capture_output=True, text=True,
                          cwd=WORK)


def bad_input():
    cases = [
        ("an unknown material", ["Campaign/Systems=C: 0.1, 0.5; D: 0.33, 0.5",
                                 "Runs 1/Systems=D"], "mu = 0.33"),
        ("an angle out of range", ["Runs 1/Interface angles=30, 95"],
         "'Interface angles'"),
        ("an undeclared system", ["Runs 1/Systems=C, E"], "'E' is not declared"),
        ("a missing calibration", ["Calibration/Table=" +
                                   os.path.join(WORK, "none.csv")], "'Table'"),
    ]
    for what, sets, named in cases:
        d = os.path.join(WORK, "bad")
        shutil.rmtree(d, ignore_errors=True)
        r = validate(d, sets=sets)
        check(r.returncode == 2 and named in r.stderr,
              f"{what}: exit 2 naming {named} ({r.returncode}: "
              f"{r.stderr.strip()[:200]})")
        check(not os.path.exists(d), f"{what}: nothing written")
    # a directory that holds another campaign
    d = os.path.join(WORK, "other")
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    with open(os.path.join(d, "campaign.name"), "w") as f:
        f.write("another\n")
    r = validate(d)
    check(r.returncode == 2 and "'Directory'" in r.stderr and
          "another" in r.stderr, "another campaign's directory: exit 2 "
          f"naming Directory ({r.stderr.strip()[:200]})")
    check(not os.path.exists(os.path.join(d, "runs")),
          "another campaign's directory: no runs/")
    # --plan: every run with its cost, nothing computed or written
    d = os.path.join(WORK, "plan")
    shutil.rmtree(d, ignore_errors=True)
    r = validate(d, "--plan")
    check(r.returncode == 0, f"--plan exits 0 ({r.stderr.strip()[:200]})")
    check(r.stdout.count(": to run, about ") == 2,
          "--plan lists both runs with their cost:\n" + r.stdout)
    check("nothing was run" in r.stdout and "core-hours" in r.stdout,
          "--plan gives the total cost")
    check(not os.path.exists(d), "--plan writes nothing")


RUN_KEYS = ["name", "system", "mu1", "mu2", "alpha_deg", "offset_over_R",
            "R_over_Rmin", "length_over_Rmin", "particles", "engine",
            "I_target", "I_zone", "phi1_deg", "phi1_err", "phi2_deg",
            "phi2_err", "centre_phi1_deg", "centre_phi1_err",
            "centre_phi2_deg", "centre_phi2_err", "ratio_expected_at_I",
            "ratio_expected_quasi_static", "zone_width_over_d", "models",
            "verdicts"]
MODEL_KEYS = ["phi1_deg", "phi2_deg", "centre_phi1_deg", "centre_phi2_deg",
              "zone_width_over_d", "velocity_rms_over_V"]
VERDICT_KEYS = ["quantity", "dem", "dem_err", "model", "value",
                "difference_sigmas", "difference_percent", "pass"]


def check_report(report_dir):
    with open(os.path.join(report_dir, "report.json")) as f:
        report = json.load(f)
    check(isinstance(report.get("revision"), str) and report["revision"],
          "report.json: revision")
    runs = report.get("runs", [])
    check(len(runs) == 2, f"report.json: 2 runs ({len(runs)})")
    for r in runs:
        missing = [k for k in RUN_KEYS if k not in r]
        check(not missing, f"{r.get('name')}: every run key ({missing})")
        check(set(r.get("models", {})) == {"quasi-static", "mu(I)"},
              f"{r.get('name')}: both models ({list(r.get('models', {}))})")
        for name, m in r.get("models", {}).items():
            missing = [k for k in MODEL_KEYS if k not in m]
            check(not missing, f"{r['name']} {name}: every model key "
                  f"({missing})")
        w = r.get("zone_width_over_d", {})
        for mat in ("material1", "material2"):
            stations = w.get(mat, [])
            check(len(stations) >= 3 and all(
                set(s) >= {"s_over_R", "width", "err"} for s in stations),
                f"{r['name']}: 3 stations or more in {mat}")
            # s is signed towards B: material 1's stations lie before the
            # interface, material 2's after
            check(all((s["s_over_R"] < 0) == (mat == "material1")
                      for s in stations), f"{r['name']}: the sign of s in {mat}")
            # the DEM's zone is several grains wide, with block errors
            check(all(s["width"] is not None and 1. < s["width"] < 20. and
                      s["err"] is not None and s["err"] > 0.
                      for s in stations),
                  f"{r['name']}: DEM widths in d with errors in {mat}: "
                  f"{stations}")
        for v in r.get("verdicts", []):
            missing = [k for k in VERDICT_KEYS if k not in v]
            if missing:
                check(False, f"{r['name']}: verdict keys ({missing})")
                break
        check(len(r.get("verdicts", [])) > 10, f"{r['name']}: verdicts")
        # Snell's law with the calibrated laws at the zone's I: the
        # quasi-static continuum solve agrees with it to a fraction of a
        # percent (its own accuracy), whatever the DEM says
        q = r["models"]["quasi-static"]
        import math
        ratio = (math.sin(math.radians(q["centre_phi1_deg"])) /
                 math.sin(math.radians(q["centre_phi2_deg"])))
        check(abs(ratio / r["ratio_expected_at_I"] - 1.) < 0.01,
              f"{r['name']}: the quasi-static solve follows Snell's law "
              f"({ratio:.4f} against {r['ratio_expected_at_I']:.4f})")
    for name in ["index.html", "report.md", "profiles.csv", "fig2.png",
                 "fig3.png"] + ["fig1_%s.png" % r["name"] for r in runs]:
        check(os.path.getsize(os.path.join(report_dir, name)) > 0,
              f"report/{name} written")
    return report


def full():
    d = os.path.join(WORK, "full")
    shutil.rmtree(d, ignore_errors=True)
    t = time.time()
    r = validate(d)
    print(r.stdout)
    check(r.returncode == 0, f"the campaign exits 0 ({r.returncode}: "
          f"{r.stderr.strip()[-500:]})")
    print(f"the campaign took {time.time() - t:.0f} s")
    check("about" in r.stdout and "to go" in r.stdout,
          "the campaign's progress gives the time to go")
    report = check_report(os.path.join(d, "report"))
    stamps = {n: os.path.getmtime(os.path.join(d, "runs", n, "summary.json"))
              for n in (x["name"] for x in report["runs"])}
    # again: nothing is repeated, the same report
    r = validate(d)
    check(r.returncode == 0 and "2 finished, 0 interrupted, 0 to start; 0 "
          "continuum solves to do" in r.stdout,
          "run again: nothing to do\n" + r.stdout)
    check(all(os.path.getmtime(os.path.join(d, "runs", n, "summary.json")) == t
              for n, t in stamps.items()), "run again: no run repeated")
    with open(os.path.join(d, "report", "report.json")) as f:
        check(json.load(f) == report, "run again: the same report.json")
    # --report alone
    os.remove(os.path.join(d, "report", "report.json"))
    r = validate(d, "--report")
    check(r.returncode == 0 and os.path.exists(
        os.path.join(d, "report", "report.json")), "--report regenerates it")


# report.json's entries that depend on the machine's moment or on where the
# campaign lies, not on its results
VOLATILE = {"wall_seconds", "particle_steps_per_second", "directory",
            "parameters", "file", "grid", "machine"}


def stable(x):
    if isinstance(x, dict):
        return {k: stable(v) for k, v in x.items() if k not in VOLATILE}
    if isinstance(x, list):
        return [stable(v) for v in x]
    return x


def interruption():
    d = os.path.join(WORK, "interrupted")
    shutil.rmtree(d, ignore_errors=True)
    cmd = [SHEARZONE, "validate", CAMPAIGN, "--set", "Campaign/Directory=" + d,
           "--set", "Calibration/Table=" + TABLE, "--jobs", "1"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True, cwd=WORK)
    # stop it once the first run has a checkpoint of its shear
    runs = os.path.join(d, "runs")
    deadline = time.time() + 300
    stopped_in = None
    while time.time() < deadline and p.poll() is None:
        if os.path.isdir(runs):
            for n in os.listdir(runs):
                if n.endswith(".checkpoint") and not os.path.exists(
                        os.path.join(runs, n[:-len(".checkpoint")],
                                     "summary.json")):
                    stopped_in = n[:-len(".checkpoint")]
        if stopped_in:
            time.sleep(1.0)
            p.send_signal(signal.SIGINT)
            break
        time.sleep(0.2)
    out, _ = p.communicate(timeout=120)
    print(out)
    check(stopped_in is not None, "a DEM run wrote a checkpoint")
    check(p.returncode == 5, f"the interrupted campaign exits 5 "
          f"({p.returncode})")
    check(not os.path.exists(os.path.join(runs, stopped_in or "-",
                                          "summary.json")),
          "the interrupted run did not finish")
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=WORK)
    print(r.stdout)
    check(r.returncode == 0, f"the campaign started again exits 0 "
          f"({r.stderr.strip()[-300:]})")
    check(f"[{stopped_in}] continues from its checkpoint" in r.stdout,
          "the interrupted run continues from its checkpoint")
    with open(os.path.join(d, "report", "report.json")) as f:
        after = json.load(f)
    with open(os.path.join(WORK, "full", "report", "report.json")) as f:
        reference = json.load(f)
    a, b = stable(after), stable(reference)
    check(a == b, "report.json equals the uninterrupted campaign's"
          + ("" if a == b else ": " + first_difference(a, b)))


def first_difference(a, b, path=""):
    if type(a) != type(b):
        return f"{path}: {a!r} against {b!r}"
    if isinstance(a, dict):
        for k in sorted(set(a) | set(b)):
            if a.get(k) != b.get(k):
                return first_difference(a.get(k), b.get(k), path + "/" + k)
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{path}: {len(a)} items against {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            if x != y:
                return first_difference(x, y, f"{path}[{i}]")
    return f"{path}: {a!r} against {b!r}"


os.makedirs(WORK, exist_ok=True)
{"bad-input": bad_input, "full": full, "interruption": interruption}[STEP]()
print(f"{len(failures)} failed" if failures else "every check passed")
sys.exit(1 if failures else 0)
