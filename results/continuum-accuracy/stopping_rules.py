#!/usr/bin/env python3
"""Stopping rules for the adaptive cycles, compared offline on the 7-cycle
runs that estimators.py keeps in estimators/ (one summary.json per scene,
every cycle's reported angles, centre-line angles, errors against the exact
reference).

For each bar scene (one crossing, more than 0.02 R from a cut point:
in_bar_exact of compare_settings.py; the grid's 45, or those of a held-out
set of estimators.py --heldout) it finds the first cycle from 4 on (Adaptive cycles)
at which a rule stops, and whether the reported angles and point are then
within the bar (0.05 deg, 1e-3 R). The oracle stops at the first cycle from
4 on that is within the bar: no rule that uses only what a run can see can
stop earlier. A rule that stops a scene early at an error above the bar is
a miss.

usage: results/continuum-accuracy/stopping_rules.py [DIR]
Reads DIR/*.json (default estimators/) only, no runs; prints the table
that stopping_rules.log holds.
"""
import glob
import json
import math
import os
import sys

from compare_settings import in_bar_exact

here = os.path.dirname(os.path.abspath(__file__))
FIRST = 4        # Adaptive cycles
TARGET = 0.05    # deg, Target angle accuracy and the bar
POINT_BAR = 1e-3  # R


def angles(cycle, prefix):
    a, b = cycle.get(prefix + "phi1_deg"), cycle.get(prefix + "phi2_deg")
    return None if a is None else (a, b)


def change(a, b):
    if a is None or b is None:
        return math.inf
    return max(abs(a[0] - b[0]), abs(a[1] - b[1]))


def load(directory):
    scenes = []
    for f in sorted(glob.glob(os.path.join(directory, "*.json"))):
        s = json.load(open(f))
        ex = s["exact"]
        name = os.path.basename(f)[:-5]
        if not in_bar_exact(ex):
            continue
        cycles = s["cycles"]
        within = []
        for c in cycles:
            e = c.get("errors", {})
            ok = (e.get("phi1_deg") is not None and
                  abs(e["phi1_deg"]) <= TARGET and abs(e["phi2_deg"]) <= TARGET and
                  abs(e["refraction_point_over_R"]) <= POINT_BAR)
            err = (max(abs(e["phi1_deg"]), abs(e["phi2_deg"]))
                   if e.get("phi1_deg") is not None else None)
            within.append((ok, err))
        scenes.append(dict(name=name, revision=s.get("revision"),
                           reported=[angles(c, "") for c in cycles],
                           extrapolated=[angles(c, "extrapolated_") for c in cycles],
                           centre=[angles(c, "centre_line_") for c in cycles],
                           within=within))
    return scenes


# Each rule: the estimated uncertainty (deg) at cycle k from what the run
# has seen up to k; the run stops at the first k >= FIRST where it is at
# most TARGET.
def guarded(s, k):
    """The default of aca0229: the change, or a quarter of the change one
    cycle before where that is larger (the change alone where there is none
    before)."""
    a = change(s["extrapolated"][k], s["extrapolated"][k - 1])
    b = change(s["extrapolated"][k - 1], s["extrapolated"][k - 2])
    return a if not math.isfinite(b) else max(a, 0.25 * b)


def guarded_centre(s, k):
    """The default since f67d5f4: guarded, or a quarter of the centre line's
    change where that is larger."""
    c = change(s["centre"][k], s["centre"][k - 1])
    return max(guarded(s, k), 0.25 * c) if math.isfinite(c) else guarded(s, k)


RULES = [
    ("change of the extrapolated angles (default before aca0229)",
     lambda s, k: change(s["extrapolated"][k], s["extrapolated"][k - 1])),
    ("the change or a quarter of the change before (default of aca0229)", guarded),
    ("that, or a quarter of the centre line's change (default)", guarded_centre),
    ("half that change",
     lambda s, k: 0.5 * change(s["extrapolated"][k], s["extrapolated"][k - 1])),
    ("extrapolated minus centre line on the last mesh",
     lambda s, k: change(s["extrapolated"][k], s["centre"][k])),
    ("change of the centre line",
     lambda s, k: change(s["centre"][k], s["centre"][k - 1])),
    ("geometric tail of the changes (ratio of the last two, at most 0.8)",
     lambda s, k: geometric(s, k)),
    # the others tried with the quarter rule (2026-12-18), on the grid and
    # seed 1 before seed 2 was looked at
    ("the change or half the change before",
     lambda s, k: max(change(s["extrapolated"][k], s["extrapolated"][k - 1]),
                      0.5 * change(s["extrapolated"][k - 1], s["extrapolated"][k - 2]))),
    ("the change or 0.25 of the centre line's change",
     lambda s, k: centre_guard(s, k, 0.25)),
    ("the change or 0.35 of the centre line's change",
     lambda s, k: centre_guard(s, k, 0.35)),
    ("the change or 0.5 of the centre line's change",
     lambda s, k: centre_guard(s, k, 0.5)),
    ("the change, where the centre line's last two changes have one sign",
     lambda s, k: centre_ratio(s, k, 0., math.inf)),
    ("the change, where the centre line's last two changes have a ratio in [0, 1]",
     lambda s, k: centre_ratio(s, k, 0., 1.)),
    ("the change, where the centre line's last two changes have a ratio in [0.2, 0.8]",
     lambda s, k: centre_ratio(s, k, 0.2, 0.8)),
]


def centre_guard(s, k, c):
    return max(change(s["extrapolated"][k], s["extrapolated"][k - 1]),
               c * change(s["centre"][k], s["centre"][k - 1]))


def signed_change(a, b):
    """The change of the angle that changes more, with its sign."""
    if a is None or b is None:
        return None
    d = (a[0] - b[0], a[1] - b[1])
    return d[0] if abs(d[0]) > abs(d[1]) else d[1]


def centre_ratio(s, k, lo, hi):
    a = signed_change(s["centre"][k], s["centre"][k - 1])
    b = signed_change(s["centre"][k - 1], s["centre"][k - 2])
    if a is None or b is None or b == 0 or not lo <= a / b <= hi:
        return math.inf
    return change(s["extrapolated"][k], s["extrapolated"][k - 1])


def geometric(s, k):
    a = change(s["extrapolated"][k], s["extrapolated"][k - 1])
    b = change(s["extrapolated"][k - 1], s["extrapolated"][k - 2])
    if not (math.isfinite(a) and math.isfinite(b)) or b == 0 or a >= b:
        return math.inf
    r = min(a / b, 0.8)
    return a * r / (1 - r)


def histogram(ks):
    h = {}
    for k in ks:
        h[k] = h.get(k, 0) + 1
    # cycles in order, "never" (no cycle within the bar) last
    order = sorted(h, key=lambda k: (isinstance(k, str), 0 if isinstance(k, str) else k))
    return ", ".join(f"{k}: {h[k]}" for k in order)


def main():
    scenes = load(sys.argv[1] if len(sys.argv) > 1 else
                  os.path.join(here, "estimators"))
    last = min(len(s["within"]) for s in scenes) - 1
    revisions = sorted({s["revision"] for s in scenes if s["revision"]})
    print(f"stopping_rules.py: {len(scenes)} bar scenes, {last} cycles each, "
          f"runs of revision {', '.join(revisions)} (estimators.py)")
    oracle = []
    for s in scenes:
        k = next((k for k in range(FIRST, last + 1) if s["within"][k][0]), None)
        oracle.append(k)
    print(f"oracle (first cycle from {FIRST} on within the bar): "
          + histogram(k if k is not None else "never" for k in oracle))
    for s, k in zip(scenes, oracle):
        if k is None or k > FIRST:
            errs = " ".join("-" if e is None else f"{e:.3f}"
                            for _, e in s["within"][FIRST:])
            print(f"  {s['name']}: first within at cycle {k}; worst angle "
                  f"error from cycle {FIRST} on: {errs} deg")
    for name, rule in RULES:
        ks, misses = [], []
        for s in scenes:
            k = next((k for k in range(FIRST, last + 1)
                      if rule(s, k) <= TARGET), last)
            ks.append(k)
            if not s["within"][k][0]:
                misses.append(f"{s['name']} (cycle {k}, "
                              f"{s['within'][k][1]:.3f} deg)")
        print(f"{name}: cycles {histogram(ks)}; {len(misses)} misses"
              + (": " + ", ".join(misses) if misses else ""))


if __name__ == "__main__":
    main()
