#!/usr/bin/env python3
"""Draw the page of `shearzone validate`: reads DIR/report.json and
DIR/profiles.csv (and the DEM runs' fields.csv / spheres.csv and the
models' grid.csv that report.json names, relative to DIR) and writes, in
DIR:

* fig2.png: the paper's Fig. 2 per system: phi1, phi2 and
  sin phi1 / sin phi2 against the interface angle alpha, DEM (both
  definitions of the zone) against the models and the exact Snell paths;
* fig3.png: the paper's Fig. 3: mu_eff against mu, one curve per
  calibration curve, the plane-shear points, the materials used;
* fig_ratio_vs_I.png: sin phi1 / sin phi2 against I_zone (log axis), one
  panel per pair of frictions: every oblique run (centre line filled,
  largest shear rate open, a colour per system, a shape per alpha), the
  models' centre-line ratios, and calibration.ratio_curves (the calibrated
  mu_eff2 / mu_eff1 with its +-1 standard-error band, dashed outside the
  measured [I_min, I_max], the quasi-static value at the left edge); where
  report.json has no ratio curves, the calibrated ratio at each run's
  I_zone;
* fig1_<run>.png per run: the paper's Fig. 1b/c: the spheres coloured by
  material and motion, the DEM shear-rate map and each model's, on one
  colour scale, with the interface, the exact paths and the refraction
  points;
* profiles_<run>.png per run: the velocity across the zone at each station
  and the zone width against the distance from the interface;
* index.html (one self-contained page, images by relative file name) and
  report.md (the same as markdown), with the comparisons table
  (`comparisons`), the runs' overview (each run's centre-line ratio
  against the calibrated one, against the fitted interface, its set-up
  variants) and per run the interfaces before and after the shear.

The newer keys (the runs' `*_sin_ratio*`, `interface_measured`,
`interface_before_shear`, the variants, `calibration.ratio_curves`,
`comparisons`) may be absent or null, as in older reports: the ratios are
then computed from the angles, the rest is left out.

The shear-rate maps of Fig. 1 share one linear colour scale, gamma_dot t_i
from 0 to the 99th percentile of the DEM map's valid nodes (the models'
where the run has no DEM map); a model's narrower zone saturates it.

Every number may be missing (null or NaN): it is shown as "–". Exit
status: 0; 1 if report.json is missing or malformed (message on stderr,
nothing written); 3 if the page was written but a figure could not be
drawn (a bug: the traceback on stderr, the page says which). Any other
missing piece (profiles.csv, a run's directory, a model's grid) is left
out of the page with a warning on stderr. The runs' figures are drawn in
parallel with the report's own, one process per CPU (at most 8).

usage: validation_report.py DIR
"""
import csv
import html
import json
import math
import os
import re
import sys
import traceback
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.patheffects as pe  # noqa: E402
import matplotlib.ticker  # noqa: E402
import matplotlib.transforms  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Patch  # noqa: E402

DASH = "\u2013"
DPI = 100
# a sphere moving with a wall half: |<v_z>| above V/4, halfway between the
# zone's centre (0) and the walls (+-V/2), as scripts/plot_cylinder.py
MOVING = 0.25
# Fig. 1b's colours: material 1 (side of A) in yellows/browns, material 2
# in blues; light: with the upper half (+V/2), medium: with the lower half
# (-V/2), dark: sheared (in between); wall spheres grey
SPHERE_COLOURS = {
    (1, "upper"): "#fee391", (1, "lower"): "#fe9929",
    (1, "sheared"): "#8c2d04",
    (2, "upper"): "#c6dbef", (2, "lower"): "#4292c6",
    (2, "sheared"): "#08306b",
}
WALL_COLOUR = "0.6"
MODEL_COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:purple",
                 "tab:brown", "tab:pink", "tab:olive", "tab:cyan"]
DEM_COLOUR = "k"
# the overlays on every Fig. 1 panel; the halo keeps them visible on the
# dark maps and on the light spheres alike
INTERFACE_STYLE = dict(color="#e41a1c", lw=1.4, ls="-")
MEASURED_INTERFACE_STYLE = dict(color="#e41a1c", lw=1.2, ls=(0, (1, 1.5)))
PATH_STYLES = {"quasi-static": dict(color="#00e5ff", lw=1.2, ls="-"),
               "at_I_zone": dict(color="#00e5ff", lw=1.2, ls=(0, (4, 2)))}
# Snell's path for the interface fitted to the spheres (drawn on the
# sphere panel only, beside that interface)
MEASURED_PATH_STYLE = dict(color="#00e5ff", lw=1.0, ls=(0, (1, 1.5)))
HALO = [pe.withStroke(linewidth=2.8, foreground="k")]
POINT_STYLES = {"largest": dict(marker="o", ms=7, mfc="#00e5ff", mec="k",
                                mew=1.0, ls="none"),
                "centre": dict(marker="s", ms=6, mfc="#7fff00", mec="k",
                               mew=1.0, ls="none")}
# the ratio against I: one colour per system (ColorBrewer's Dark2, apart
# from the models' colours of Fig. 2), a marker shape per interface angle,
# a small marker per model
RATIO_FIGURE = "fig_ratio_vs_I.png"
SYSTEM_COLOURS = ["#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e",
                  "#e6ab02", "#a6761d", "#666666"]
ALPHA_MARKERS = ["o", "s", "^", "D", "v", "p", "h", "P", "X", "*"]
MODEL_MARKERS = ["x", "+", "1", "2", "3", "4"]
CURVE_COLOUR = "0.15"
# runs at nearly the same I are spread along I by at least this (decades);
# a run's two definitions lie RATIO_PAIR apart about its position
RATIO_SPACING = 0.03
RATIO_PAIR = 0.011
# a run's set-up variants and their defaults (the campaign's reference)
VARIANTS = (("friction_mixing", "mixing", "minimum"),
            ("wall_roughness", "wall", "random"),
            ("preparation", "preparation", "first material"))


class ReportError(Exception):
    """report.json is missing or malformed."""


def warn(message):
    print("validation_report: warning: " + message, file=sys.stderr)


# ------------------------------------------------------------- numbers

def num(x):
    """x as a float, NaN for None and anything that is not a number."""
    if isinstance(x, bool):
        return float(x)
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def known(x):
    return math.isfinite(num(x))


def fmt(x, digits=3):
    """x to `digits` significant digits, "–" where unknown."""
    v = num(x)
    if not math.isfinite(v):
        return DASH
    if v == 0:
        return "0"
    if abs(v) >= 10 ** digits or abs(v) < 1e-3:
        return "%.*g" % (digits, v)
    decimals = max(0, digits - 1 - int(math.floor(math.log10(abs(v)))))
    return "%.*f" % (decimals, v)


def friction(x):
    """A microscopic friction as given (0.5, not 0.500)."""
    v = num(x)
    return "%g" % v if math.isfinite(v) else DASH


def fixed(x, decimals):
    v = num(x)
    if not math.isfinite(v):
        return DASH
    text = "%.*f" % (decimals, v)
    # no "-0.0" for a value that rounds to zero
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def pm(value, err):
    """value +- err with the error to 2 significant digits and the value to
    the same decimal place; the value alone where the error is unknown."""
    v, e = num(value), num(err)
    if not math.isfinite(v):
        return DASH
    if not math.isfinite(e) or e <= 0:
        return fmt(v)
    decimals = max(0, 1 - int(math.floor(math.log10(e))))
    return "%.*f \u00b1 %.*f" % (decimals, v, decimals, e)


def point_text(p):
    if not isinstance(p, (list, tuple)) or len(p) != 2 or \
            not (known(p[0]) and known(p[1])):
        return DASH
    return "(%.3f, %.3f)" % (num(p[0]), num(p[1]))


def as_point(p):
    if isinstance(p, (list, tuple)) and len(p) == 2 and known(p[0]) \
            and known(p[1]):
        return num(p[0]), num(p[1])
    return None


def sin_ratio(phi1, err1, phi2, err2):
    """sin phi1 / sin phi2 and its error from the angles' errors (deg);
    NaN where a sine vanishes (alpha = 0: 0/0)."""
    p1, p2 = num(phi1), num(phi2)
    if not (math.isfinite(p1) and math.isfinite(p2)):
        return float("nan"), float("nan")
    s1, s2 = math.sin(math.radians(p1)), math.sin(math.radians(p2))
    if abs(s1) < 1e-9 or abs(s2) < 1e-9:
        return float("nan"), float("nan")
    r = s1 / s2
    e1, e2 = num(err1), num(err2)
    if not (math.isfinite(e1) and math.isfinite(e2)):
        return r, float("nan")
    e = abs(r) * math.hypot(math.radians(e1) / math.tan(math.radians(p1)),
                            math.radians(e2) / math.tan(math.radians(p2)))
    return r, e


def errorbar(ax, x, y, yerr, fmt, label=None, capsize=2, **style):
    """Markers (and the line of fmt) at every finite point, error bars only
    where the error is known (matplotlib refuses all-NaN errors)."""
    x, y, e = (np.array([num(v) for v in a]) for a in (x, y, yerr))
    ok = np.isfinite(x) & np.isfinite(y)
    line = ax.plot(x[ok], y[ok], fmt, label=label, **style)[0]
    bars = ok & np.isfinite(e) & (e > 0)
    if bars.any():
        ax.errorbar(x[bars], y[bars], yerr=e[bars], fmt="none",
                    ecolor=line.get_color(), capsize=capsize,
                    elinewidth=style.get("lw", 1.0), zorder=line.get_zorder())
    return line


def at_zero_alpha(run):
    return known(run.get("alpha_deg")) and abs(num(run["alpha_deg"])) < 1e-9


def dem_ratio(run, which):
    """The DEM's sin phi1 / sin phi2 and its error for `which` ("centre":
    the centre line, "largest": the largest shear rate): report.json's
    `centre_sin_ratio` / `largest_sin_ratio` (and `_err`) where given, else
    from the angles; NaN at alpha = 0."""
    key = which + "_sin_ratio"
    if known(run.get(key)):
        return num(run[key]), num(run.get(key + "_err"))
    if at_zero_alpha(run):
        return float("nan"), float("nan")
    p = "centre_" if which == "centre" else ""
    return sin_ratio(run.get(p + "phi1_deg"), run.get(p + "phi1_err"),
                     run.get(p + "phi2_deg"), run.get(p + "phi2_err"))


def model_ratio(model, which, zero):
    """A model's own sin-ratio (its `centre_sin_ratio` /
    `largest_sin_ratio`, else from its angles)."""
    key = which + "_sin_ratio"
    if known(model.get(key)):
        return num(model[key])
    if zero:
        return float("nan")
    p = "centre_" if which == "centre" else ""
    return sin_ratio(model.get(p + "phi1_deg"), 0,
                     model.get(p + "phi2_deg"), 0)[0]


def difference(value, err, reference, reference_err):
    """(value - reference, its error, in combined standard errors, in %
    of |reference|), NaN where unknown; an unknown error counts as 0 in
    the combination unless both are unknown."""
    v, e, r, re_ = (num(x) for x in (value, err, reference, reference_err))
    d = v - r
    errs = [x for x in (e, re_) if math.isfinite(x)]
    de = math.hypot(*errs) if errs else float("nan")
    sig = d / de if math.isfinite(de) and de > 0 else float("nan")
    pct = 100.0 * d / abs(r) if math.isfinite(r) and r != 0 \
        else float("nan")
    return d, de, sig, pct


def given_or(value, fallback):
    return num(value) if known(value) else num(fallback)


def centre_vs_expected(run):
    """The DEM's centre-line ratio against the calibrated one at I_zone,
    (sigmas, percent): report.json's
    `centre_sin_ratio_vs_expected_sigmas` / `_percent` where given, else
    computed the same way (DEM - calibrated over the combined standard
    error; in % of the calibrated ratio)."""
    r, e = dem_ratio(run, "centre")
    _, _, sig, pct = difference(r, e, run.get("ratio_expected_at_I"),
                                run.get("ratio_expected_at_I_err"))
    return (given_or(run.get("centre_sin_ratio_vs_expected_sigmas"), sig),
            given_or(run.get("centre_sin_ratio_vs_expected_percent"), pct))


def measured_interface(run):
    """`interface_measured` (an object) or {}."""
    m = run.get("interface_measured")
    return m if isinstance(m, dict) else {}


def measured_centre_ratio(run):
    """The centre line's (ratio, err, sigmas, percent) against the fitted
    interface, from `interface_measured` (the ratio from its angles where
    not given; the differences against the calibrated ratio at I_zone)."""
    m = measured_interface(run)
    if not m:
        nan = float("nan")
        return nan, nan, nan, nan
    if known(m.get("centre_sin_ratio")):
        r, e = num(m["centre_sin_ratio"]), num(m.get("centre_sin_ratio_err"))
    elif at_zero_alpha(run):
        # 0/0 as for the set interface (a fitted line a little off the
        # nominal one does not make the angles' ratio meaningful)
        r = e = float("nan")
    else:
        r, e = sin_ratio(m.get("centre_phi1_deg"), m.get("centre_phi1_err"),
                         m.get("centre_phi2_deg"), m.get("centre_phi2_err"))
    _, _, sig, pct = difference(r, e, run.get("ratio_expected_at_I"),
                                run.get("ratio_expected_at_I_err"))
    return r, e, given_or(m.get("centre_sin_ratio_vs_expected_sigmas"),
                          sig), pct


def variants(run):
    """The run's set-up variants that differ from the defaults, e.g.
    ["mixing maximum", "wall lattice"]."""
    out = []
    for key, word, default in VARIANTS:
        v = run.get(key)
        if isinstance(v, str) and v and v != default:
            out.append("%s %s" % (word, v))
    return out


def system_names(report):
    """The systems in report.json's order, then any only the runs name."""
    names = [s["name"] for s in report.get("systems") or []]
    for r in report["runs"]:
        if r.get("system") not in names:
            names.append(r.get("system"))
    return names


def system_colours(report):
    return {s: SYSTEM_COLOURS[k % len(SYSTEM_COLOURS)]
            for k, s in enumerate(system_names(report))}


def friction_key(mu1, mu2):
    a, b = num(mu1), num(mu2)
    if not (math.isfinite(a) and math.isfinite(b)):
        return None
    return (round(a, 9), round(b, 9))


def dodge(xs, spacing):
    """Positions for the values xs (in any order) at least `spacing`
    apart: every cluster of values closer than that is spread evenly
    about its mean, clusters merged until none overlap; the order is
    kept."""
    order = sorted(range(len(xs)), key=lambda k: xs[k])
    groups = [[xs[k], 1, [k]] for k in order]    # mean, count, members
    merged = True
    while merged:
        merged = False
        for g in range(len(groups) - 1):
            a, b = groups[g], groups[g + 1]
            a_hi = a[0] + spacing * (a[1] - 1) / 2.0
            b_lo = b[0] - spacing * (b[1] - 1) / 2.0
            if b_lo - a_hi < spacing - 1e-12:
                n = a[1] + b[1]
                groups[g] = [(a[0] * a[1] + b[0] * b[1]) / n, n, a[2] + b[2]]
                del groups[g + 1]
                merged = True
                break
    out = [0.0] * len(xs)
    for mean, n, members in groups:
        for j, k in enumerate(members):
            out[k] = mean + spacing * (j - (n - 1) / 2.0)
    return out


# ------------------------------------------------------------- files

def write_text(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def save_figure(fig, path):
    tmp = path + ".tmp"
    fig.savefig(tmp, format="png", dpi=DPI)
    plt.close(fig)
    os.replace(tmp, path)


def safe_names(names):
    """name -> a file-name fragment of [A-Za-z0-9._-], unique."""
    out, taken = {}, set()
    for name in names:
        base = re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("._") or "run"
        candidate, k = base, 2
        while candidate.lower() in taken:
            candidate = "%s-%d" % (base, k)
            k += 1
        taken.add(candidate.lower())
        out[name] = candidate
    return out


def read_table(path):
    """header -> column array of a numeric CSV file (NaN for empty or
    non-numeric cells), or None with a warning if unreadable."""
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            header = next(reader)
            width = len(header)
            try:
                # the fast path: a plain numeric table
                data = np.loadtxt(f, delimiter=",", ndmin=2)
                if data.shape[1] != width:
                    raise ValueError("ragged")
            except ValueError:
                # empty or non-numeric cells, ragged rows: cell by cell
                f.seek(0)
                reader = csv.reader(f)
                next(reader)
                rows = [[num(c) for c in row] for row in reader if row]
                data = np.array([row[:width] + [float("nan")] *
                                 (width - len(row)) for row in rows])
    except (OSError, StopIteration, csv.Error) as e:
        warn("%s: %s" % (path, e))
        return None
    if data.size == 0:
        warn("%s: no rows" % path)
        return None
    return {h.strip(): data[:, k] for k, h in enumerate(header)}


def regular_grid(table, value, valid="valid"):
    """(xs, ys, values[j, i]) of a CSV on a regular grid, NaN where not
    valid; placed by coordinate, so any row order works."""
    x, y = table["x_over_R"], table["y_over_R"]
    xs, ys = np.unique(x[np.isfinite(x)]), np.unique(y[np.isfinite(y)])
    grid = np.full((len(ys), len(xs)), np.nan)
    ok = np.isfinite(x) & np.isfinite(y)
    if valid in table:
        ok &= table[valid] == 1
    i = np.searchsorted(xs, x[ok])
    j = np.searchsorted(ys, y[ok])
    grid[j, i] = table[value][ok]
    return xs, ys, grid


# ------------------------------------------------------------- report.json

def expect(cond, where, what):
    if not cond:
        raise ReportError("%s %s" % (where, what))


def load_report(directory):
    path = os.path.join(directory, "report.json")
    if not os.path.exists(path):
        raise ReportError("%s does not exist" % path)
    try:
        with open(path, encoding="utf-8") as f:
            report = json.load(f)
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError("%s: cannot be read: %s" % (path, e))
    except json.JSONDecodeError as e:
        raise ReportError("%s: not JSON: %s" % (path, e))
    where = path + ":"
    expect(isinstance(report, dict), where, "is not a JSON object")
    for key in ("campaign", "machine", "calibration", "tolerances"):
        expect(report.get(key) is None or isinstance(report[key], dict),
               where, "'%s' is not an object" % key)
    for key in ("systems", "verdicts"):
        expect(report.get(key) is None or isinstance(report[key], list),
               where, "'%s' is not a list" % key)
    expect("runs" in report, where, "has no 'runs'")
    expect(isinstance(report["runs"], list), where, "'runs' is not a list")
    for k, s in enumerate(report.get("systems") or []):
        expect(isinstance(s, dict) and isinstance(s.get("name"), str),
               where, "systems[%d] is not an object with a name" % k)
    for k, v in enumerate(report.get("verdicts") or []):
        expect(isinstance(v, dict), where, "verdicts[%d] is not an object" % k)
    names = set()
    for k, run in enumerate(report["runs"]):
        at = "runs[%d]" % k
        expect(isinstance(run, dict), where, at + " is not an object")
        expect(isinstance(run.get("name"), str) and run["name"], where,
               at + " has no name")
        expect(run["name"] not in names, where,
               at + ": the name '%s' is taken twice" % run["name"])
        names.add(run["name"])
        at = "run '%s'" % run["name"]
        for key in ("models", "exact_path", "zone_width_over_d"):
            expect(run.get(key) is None or isinstance(run[key], dict),
                   where, "%s: '%s' is not an object" % (at, key))
        expect(run.get("verdicts") is None
               or isinstance(run["verdicts"], list), where,
               at + ": 'verdicts' is not a list")
        for name, m in (run.get("models") or {}).items():
            expect(isinstance(m, dict), where,
                   "%s: model '%s' is not an object" % (at, name))
        widths = [run.get("zone_width_over_d")] + \
            [m.get("zone_width_over_d")
             for m in (run.get("models") or {}).values()]
        for w in widths:
            for side in (w or {}).values():
                expect(side is None or (isinstance(side, list) and all(
                    isinstance(p, dict) for p in side)), where,
                    at + ": a zone_width_over_d list is malformed")
    calibration = report.get("calibration") or {}
    for key in ("curves", "measured", "materials_used"):
        expect(calibration.get(key) is None
               or isinstance(calibration[key], list), where,
               "calibration '%s' is not a list" % key)
    for c in calibration.get("curves") or []:
        expect(isinstance(c, dict) and (c.get("points") is None or
                                        isinstance(c["points"], list)),
               where, "a calibration curve is malformed")
    return report


def load_profiles(directory):
    """run -> [row dicts] of profiles.csv (empty where missing)."""
    path = os.path.join(directory, "profiles.csv")
    out = {}
    if not os.path.exists(path):
        warn("%s is missing: no velocity profiles" % path)
        return out
    try:
        with open(path, newline="", encoding="utf-8") as f:
            for r in csv.DictReader(f):
                if not r.get("run"):
                    continue
                out.setdefault(r["run"], []).append({
                    "source": r.get("source") or "?",
                    "material": int(num(r.get("material")))
                    if known(r.get("material")) else None,
                    "station": int(num(r.get("station")))
                    if known(r.get("station")) else None,
                    "s_over_R": num(r.get("s_over_R")),
                    "n": num(r.get("n_over_d")),
                    "u": num(r.get("u_over_V")),
                    "err": num(r.get("u_err"))})
    except (OSError, csv.Error, UnicodeDecodeError) as e:
        warn("%s: %s: no velocity profiles" % (path, e))
        return {}
    return out


def all_verdicts(report):
    """The top-level verdicts, or the runs' own with the run added."""
    top = report.get("verdicts")
    if top:
        return top
    return [dict(v, run=r["name"]) for r in report["runs"]
            for v in (r.get("verdicts") or []) if isinstance(v, dict)]


def model_names(report, profiles):
    names = []
    for run in report["runs"]:
        for m in (run.get("models") or {}):
            if m not in names:
                names.append(m)
    for rows in profiles.values():
        for r in rows:
            if r["source"] != "DEM" and r["source"] not in names:
                names.append(r["source"])
    return names


# ------------------------------------------------------------- Fig. 2

def fig2(report, colours, path):
    runs = report["runs"]
    systems = [s["name"] for s in report.get("systems") or []]
    for r in runs:
        if r.get("system") not in systems:
            systems.append(r.get("system"))
    systems = [s for s in systems
               if any(r.get("system") == s for r in runs)] or [None]
    info = {s["name"]: s for s in report.get("systems") or []}
    models = [m for m in colours
              if any(m in (r.get("models") or {}) for r in runs)]
    fig, axes = plt.subplots(len(systems), 3, squeeze=False,
                             figsize=(12.5, 3.2 * len(systems) + 0.6))
    # small horizontal shifts so that coinciding markers stay visible
    sources = ["DEM"] + models
    shift = {s: 0.8 * (k - (len(sources) - 1) / 2.0)
             for k, s in enumerate(sources)}

    def lines(ax, rs, values, style):
        # one line per offset and target I through the mean at each alpha
        # (runs of several sizes share an alpha), a tick at each point so
        # that a single run shows too
        groups = {}
        for r in rs:
            key = (fmt(r.get("offset_over_R")), fmt(r.get("I_target")))
            groups.setdefault(key, {}).setdefault(
                num(r.get("alpha_deg")), []).append(values(r))
        for by_alpha in groups.values():
            pts = sorted((a, float(np.mean(v))) for a, v in by_alpha.items())
            pts = [p for p in pts if math.isfinite(p[0])
                   and math.isfinite(p[1])]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts],
                        marker="_", ms=14, **style)

    qs_line = dict(color="0.45", lw=1.2, ls="-")
    at_i_line = dict(color="0.45", lw=1.2, ls="--")
    for row, system in enumerate(systems):
        rs = [r for r in runs if r.get("system") == system]
        rs.sort(key=lambda r: num(r.get("alpha_deg")))
        alphas = [num(r.get("alpha_deg")) for r in rs]
        s = info.get(system, {})
        title = "system %s" % (system if system is not None else DASH)
        if known(s.get("mu1")) or known(s.get("mu2")):
            title += ": $\\mu_1$ = %s, $\\mu_2$ = %s" % (
                friction(s.get("mu1")), friction(s.get("mu2")))
        for col, k in ((0, 1), (1, 2)):
            ax = axes[row][col]

            def exact(r, which, k=k):
                p = ((r.get("exact_path") or {}).get(which) or {})
                return num(p.get("phi%d_deg" % k))
            lines(ax, rs, lambda r: exact(r, "quasi-static"), qs_line)
            lines(ax, rs, lambda r: exact(r, "at_I_zone"), at_i_line)
            x = [a + shift["DEM"] for a in alphas]
            errorbar(ax, x, [r.get("phi%d_deg" % k) for r in rs],
                     [r.get("phi%d_err" % k) for r in rs], "o",
                     color=DEM_COLOUR, ms=5)
            errorbar(ax, x, [r.get("centre_phi%d_deg" % k) for r in rs],
                     [r.get("centre_phi%d_err" % k) for r in rs], "s",
                     color=DEM_COLOUR, mfc="w", ms=5)
            for m in models:
                x = [a + shift[m] for a in alphas]
                ms = [(r.get("models") or {}).get(m) or {} for r in rs]
                ax.plot(x, [num(q.get("phi%d_deg" % k)) for q in ms], "o",
                        color=colours[m], ms=5, mfc="none", mew=1.3)
                ax.plot(x, [num(q.get("centre_phi%d_deg" % k)) for q in ms],
                        "s", color=colours[m], ms=5, mfc="none", mew=1.3)
            ax.set_ylabel("$\\phi_%d$ (deg)" % k)
            ax.set_title("%s: $\\phi_%d$" % (title, k), fontsize=10)

        ax = axes[row][2]
        lines(ax, rs, lambda r: num(r.get("ratio_expected_quasi_static")),
              qs_line)
        lines(ax, rs, lambda r: num(r.get("ratio_expected_at_I")),
              at_i_line)
        keep = [r for r in rs if not at_zero_alpha(r)]
        for key, marker, face in (("", "o", DEM_COLOUR),
                                  ("centre_", "s", "w")):
            rr = [sin_ratio(r.get(key + "phi1_deg"), r.get(key + "phi1_err"),
                            r.get(key + "phi2_deg"), r.get(key + "phi2_err"))
                  for r in keep]
            errorbar(ax, [num(r["alpha_deg"]) + shift["DEM"] for r in keep],
                     [v[0] for v in rr], [v[1] for v in rr], marker,
                     color=DEM_COLOUR, mfc=face, ms=5)
        for m in models:
            for key, marker in (("", "o"), ("centre_", "s")):
                ms = [(r.get("models") or {}).get(m) or {} for r in keep]
                ax.plot([num(r["alpha_deg"]) + shift[m] for r in keep],
                        [sin_ratio(q.get(key + "phi1_deg"), 0,
                                   q.get(key + "phi2_deg"), 0)[0]
                         for q in ms], marker, color=colours[m], ms=5,
                        mfc="none", mew=1.3)
        ax.set_ylabel("sin $\\phi_1$ / sin $\\phi_2$")
        ax.set_title("%s: refraction index" % title, fontsize=10)
        for ax in axes[row]:
            ax.grid(alpha=0.3)
            finite = [a for a in alphas if math.isfinite(a)]
            if finite:
                ax.set_xlim(min(finite) - 5, max(finite) + 5)
        axes[row][0].set_xlabel("$\\alpha$ (deg)")
        axes[row][1].set_xlabel("$\\alpha$ (deg)")
        axes[row][2].set_xlabel("$\\alpha$ (deg)")

    handles = [
        Line2D([], [], marker="o", color=DEM_COLOUR, ls="none",
               label="DEM, largest shear rate on the interface"),
        Line2D([], [], marker="s", color=DEM_COLOUR, mfc="w", ls="none",
               label="DEM, centre line (u = 0)"),
        Line2D([], [], **qs_line,
               label="exact path / ratio, quasi-static laws"),
        Line2D([], [], **at_i_line,
               label="exact path / ratio, laws at I_zone")]
    for m in models:
        handles.append(Line2D([], [], marker="o", color=colours[m],
                              mfc="none", ls="none",
                              label="%s (o largest, \u25a1 centre)" % m))
    fig.legend(handles=handles, loc="upper center", ncol=3, fontsize=8,
               frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / fig.get_figheight()))
    save_figure(fig, path)


# ------------------------------------------------------------- Fig. 3

def fig3(calibration, path):
    fig, ax = plt.subplots(figsize=(7, 4.6))
    curves = [c for c in calibration.get("curves") or []
              if isinstance(c, dict)]
    finite_i = sorted({num(c.get("I")) for c in curves
                       if known(c.get("I")) and num(c.get("I")) > 0})
    cmap = plt.cm.viridis
    colour_of_i = {i: cmap(0.15 + 0.7 * k / max(1, len(finite_i) - 1))
                   for k, i in enumerate(finite_i)}
    quasi_static = None

    def points(c):
        ps = [p for p in c.get("points") or [] if isinstance(p, dict)]
        ps = sorted(ps, key=lambda p: num(p.get("mu")))
        return ([num(p.get("mu")) for p in ps],
                [num(p.get("mu_eff")) for p in ps],
                [num(p.get("err")) for p in ps])

    for c in curves:
        i = num(c.get("I"))
        qs = not math.isfinite(i) or i <= 0
        colour = "k" if qs else colour_of_i.get(i, "0.5")
        mu, me, err = points(c)
        if not mu:
            continue
        label = c.get("label") or ("quasi-static" if qs else "I = %g" % i)
        errorbar(ax, mu, me, err, "-o", label=label, color=colour, ms=4,
                 lw=1.5 if qs else 1.0, zorder=3 if qs else 2)
        if qs and quasi_static is None:
            quasi_static = (mu, me)
    measured = [p for p in calibration.get("measured") or []
                if isinstance(p, dict)]
    if measured:
        def colour(p):
            i = num(p.get("I"))
            for ci, c in colour_of_i.items():
                if math.isfinite(i) and abs(i - ci) <= 1e-6 * ci:
                    return c
            return "0.6"
        for k, p in enumerate(measured):
            errorbar(ax, [p.get("mu")], [p.get("mu_eff")], [p.get("err")],
                     "x", capsize=1.5, color=colour(p), ms=5, alpha=0.8,
                     lw=0.8, label="plane-shear points (colour: I of a "
                     "curve, grey: other I)" if k == 0 else None)
    used = [num(m) for m in calibration.get("materials_used") or []
            if known(m)]
    for k, m in enumerate(used):
        ax.axvline(m, color="tab:red", ls=":", lw=1.2,
                   label="materials used" if k == 0 else None)
    if used and quasi_static:
        mu, me = quasi_static
        ok = [(a, b) for a, b in zip(mu, me) if math.isfinite(a)
              and math.isfinite(b)]
        if ok:
            ys = np.interp(used, [a for a, _ in ok], [b for _, b in ok],
                           left=np.nan, right=np.nan)
            ax.plot(used, ys, "o", ms=12, mfc="none", mec="tab:red", mew=1.5,
                    zorder=4)
    ax.set_xlabel("microscopic friction $\\mu$")
    ax.set_ylabel("effective friction $\\mu_{eff}$")
    table = calibration.get("table")
    ax.set_title("calibration" + (" (%s)" % table if table else ""),
                 fontsize=10)
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="lower right")
    else:
        ax.text(0.5, 0.5, "no calibration data", ha="center",
                transform=ax.transAxes)
    fig.tight_layout()
    save_figure(fig, path)


# ------------------------------------------------------------- ratio vs I

def ratio_curves(report):
    """calibration.ratio_curves: its objects, each with `points` as a list
    of (I, ratio, err) sorted by I (I > 0, the ratio finite) and `systems`
    as a list of names ([] where not given)."""
    curves = (report.get("calibration") or {}).get("ratio_curves")
    if not isinstance(curves, list):
        return []
    out = []
    for c in curves:
        if not isinstance(c, dict):
            continue
        pts = sorted((num(p.get("I")), num(p.get("ratio")), num(p.get("err")))
                     for p in (c.get("points") if isinstance(
                         c.get("points"), list) else [])
                     if isinstance(p, dict))
        pts = [p for p in pts if math.isfinite(p[0]) and p[0] > 0
               and math.isfinite(p[1])]
        systems = c.get("systems")
        systems = [str(x) for x in systems] if isinstance(systems, list) \
            else []
        out.append(dict(c, points=pts, systems=systems))
    return out


def run_frictions(run, info):
    """The run's (mu1, mu2) key: its own frictions, else its system's."""
    s = info.get(run.get("system")) or {}
    return friction_key(given_or(run.get("mu1"), s.get("mu1")),
                        given_or(run.get("mu2"), s.get("mu2")))


def draw_ratio_curve(ax, c, colour):
    """The calibrated ratio: solid within [I_min, I_max], dashed outside,
    the +-1 standard-error band (lighter outside), the quasi-static value
    as a tick at the left edge. Returns whether any part is extrapolated."""
    pts = c["points"]
    if not pts:
        return False
    i = np.array([p[0] for p in pts])
    r = np.array([p[1] for p in pts])
    e = np.array([p[2] for p in pts])
    lo, hi = num(c.get("I_min")), num(c.get("I_max"))
    lo = lo if math.isfinite(lo) and lo > 0 else -np.inf
    hi = hi if math.isfinite(hi) and hi > 0 else np.inf
    # the range's ends as points of their own, so that the solid and
    # dashed parts and the bands meet there
    ends = [x for x in (lo, hi) if math.isfinite(x) and i[0] < x < i[-1]
            and not np.any(np.isclose(i, x, rtol=1e-9, atol=0))]
    if ends and len(i) > 1:
        li = np.log10(i)
        ok = np.isfinite(e)
        new_e = [float(np.interp(math.log10(x), li[ok], e[ok]))
                 if ok.sum() > 1 else float("nan") for x in ends]
        new_r = [float(np.interp(math.log10(x), li, r)) for x in ends]
        i = np.concatenate([i, ends])
        r = np.concatenate([r, new_r])
        e = np.concatenate([e, new_e])
        order = np.argsort(i)
        i, r, e = i[order], r[order], e[order]
    tol = 1e-9
    inside = (i >= lo * (1 - tol)) & (i <= hi * (1 + tol))
    below = i <= lo * (1 + tol)
    above = i >= hi * (1 - tol)
    if np.isfinite(e).any():
        for part, alpha in ((inside, 0.25), (below, 0.12), (above, 0.12)):
            if part.sum() > 1:
                ax.fill_between(i[part], (r - e)[part], (r + e)[part],
                                color=colour, alpha=alpha, lw=0, zorder=1)
    for part, ls in ((inside, "-"), (below, "--"), (above, "--")):
        if part.sum() > 1:
            ax.plot(i[part], r[part], ls=ls, color=colour, lw=1.5, zorder=2)
    qs, qse = num(c.get("quasi_static")), num(c.get("quasi_static_err"))
    if math.isfinite(qs):
        tr = matplotlib.transforms.blended_transform_factory(ax.transAxes,
                                                             ax.transData)
        ax.plot([0.0, 0.03], [qs, qs], transform=tr, color=colour, lw=2.6,
                solid_capstyle="butt", clip_on=False, zorder=4)
        if math.isfinite(qse) and qse > 0:
            ax.plot([0.015, 0.015], [qs - qse, qs + qse], transform=tr,
                    color=colour, lw=1.0, zorder=4)
        # the label on the side away from the curve's left end
        up = r[0] <= qs
        ax.annotate("quasi-static %s" % pm(qs, qse), (0.0, qs),
                    xycoords=tr, xytext=(2, 4 if up else -4),
                    textcoords="offset points", fontsize=7.5, color=colour,
                    va="bottom" if up else "top", ha="left", zorder=4)
    return bool(below.sum() > 1 or above.sum() > 1)


def ratio_fig(report, colours, path):
    """sin phi1 / sin phi2 against I_zone: one panel per pair of frictions
    (the systems sharing it), every oblique run (both definitions), the
    models' centre-line ratios, the calibrated ratio curves."""
    runs = report["runs"]
    curves = ratio_curves(report)
    sys_colour = system_colours(report)
    info = {s["name"]: s for s in report.get("systems") or []}
    oblique = [r for r in runs if not at_zero_alpha(r)
               and known(r.get("I_zone")) and num(r["I_zone"]) > 0
               and any(math.isfinite(dem_ratio(r, w)[0])
                       for w in ("centre", "largest"))]
    panels = []
    for key in [friction_key(c.get("mu1"), c.get("mu2")) for c in curves] \
            + [run_frictions(r, info) for r in oblique]:
        if key not in panels:
            panels.append(key)
    panels = panels or [None]
    alphas = sorted({round(num(r.get("alpha_deg")), 1) for r in oblique
                     if known(r.get("alpha_deg"))})
    marker_of = {a: ALPHA_MARKERS[k % len(ALPHA_MARKERS)]
                 for k, a in enumerate(alphas)}
    models = [m for m in colours
              if any(m in (r.get("models") or {}) for r in oblique)]
    model_marker = {m: MODEL_MARKERS[k % len(MODEL_MARKERS)]
                    for k, m in enumerate(models)}
    systems_shown = [s for s in system_names(report)
                     if any(r.get("system") == s for r in oblique)]

    # the I range: the curves' grid (1e-4 to 0.1) and every run
    xs = [p[0] for c in curves for p in c["points"]] + \
        [num(r["I_zone"]) for r in oblique]
    if xs:
        left = min(xs) / 10 ** (0.3 if curves else 0.4)
        right = max(xs) * 10 ** (0.12 if curves else 0.4)
    else:
        left, right = 1e-4, 0.1
    halo = [pe.withStroke(linewidth=2.4, foreground="w")]

    n = len(panels)
    fig, axes = plt.subplots(n, 1, squeeze=False,
                             figsize=(12.5, 3.5 * n + 0.9))
    axes = [row[0] for row in axes]
    extrapolated = fallback = False
    for ax, key in zip(axes, panels):
        here = [c for c in curves
                if friction_key(c.get("mu1"), c.get("mu2")) == key]
        for c in here:
            extrapolated |= draw_ratio_curve(ax, c, CURVE_COLOUR)
        rs = [r for r in oblique if run_frictions(r, info) == key]
        if not here:
            # no curve: the calibrated ratio at each run's I_zone
            for r in rs:
                v, e = num(r.get("ratio_expected_at_I")), \
                    num(r.get("ratio_expected_at_I_err"))
                if math.isfinite(v):
                    fallback = True
                    ax.errorbar([num(r["I_zone"])], [v],
                                yerr=[e] if math.isfinite(e) and e > 0
                                else None, fmt="_", color="0.45", ms=14,
                                mew=1.6, elinewidth=0.8, capsize=0,
                                zorder=2)
        # the vertical range: the curves, the models and the DEM points
        # whose error is below 0.5 (a point with a larger error bar would
        # set the scale for everything else; it is drawn, clipped)
        ys = [p[1] for c in here for p in c["points"]
              if left <= p[0] <= right and math.isfinite(p[1])]
        ys += [num(c.get("quasi_static")) for c in here
               if math.isfinite(num(c.get("quasi_static")))]
        clipped = 0
        pos = dodge([math.log10(num(r["I_zone"])) for r in rs],
                    RATIO_SPACING)
        for r, x in zip(rs, pos):
            colour = sys_colour.get(r.get("system"), DEM_COLOUR)
            marker = marker_of.get(round(num(r.get("alpha_deg")), 1), "o")
            for which, dx, filled in (("centre", -RATIO_PAIR / 2, True),
                                      ("largest", RATIO_PAIR / 2, False)):
                v, e = dem_ratio(r, which)
                if not math.isfinite(v):
                    continue
                if not math.isfinite(e) or e <= 0.5:
                    ys += [v - (e if math.isfinite(e) else 0.),
                           v + (e if math.isfinite(e) else 0.)]
                else:
                    clipped += 1
                ax.errorbar([10 ** (x + dx)], [v],
                            yerr=[e] if math.isfinite(e) and e > 0 else None,
                            fmt=marker, color=colour,
                            mfc=colour if filled else "w", mec=colour,
                            ms=6, mew=1.2, elinewidth=1.0, capsize=2,
                            zorder=5 if filled else 4)
            zero = at_zero_alpha(r)
            for m in models:
                q = (r.get("models") or {}).get(m)
                v = model_ratio(q, "centre", zero) if isinstance(q, dict) \
                    else float("nan")
                if math.isfinite(v):
                    ys.append(v)
                    ax.plot([10 ** x], [v], model_marker[m], color=colour,
                            ms=6, mew=1.3, zorder=6, path_effects=halo)
        if ys:
            lo, hi = min(ys), max(ys)
            pad = 0.08 * max(hi - lo, 0.1)
            ax.set_ylim(lo - pad, hi + pad)
        ax.set_xscale("log")
        ax.set_xlim(left, right)
        # plain numbers at 1, 3 of each decade (1e-4 reads as 0.0001),
        # more where the range is short
        subs = (1.0, 3.0) if math.log10(right / left) > 2 else \
            (1.0, 2.0, 3.0, 5.0)
        ax.xaxis.set_major_locator(matplotlib.ticker.LogLocator(
            base=10, subs=subs))
        ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(
            lambda v, _: "%g" % float("%.1g" % v)))
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.grid(alpha=0.3, which="major")
        ax.grid(alpha=0.12, which="minor")
        ax.set_ylabel("sin $\\phi_1$ / sin $\\phi_2$")
        if key is None:
            title = "frictions unknown"
        else:
            title = "$\\mu_1$ = %s, $\\mu_2$ = %s" % (friction(key[0]),
                                                      friction(key[1]))
        names = [s for s in systems_shown
                 if any(r.get("system") == s for r in rs)]
        for c in here:
            names += [s for s in c["systems"] if s not in names]
        if names:
            title += ": system%s %s" % ("s" if len(names) > 1 else "",
                                        ", ".join(str(s) for s in names))
        if clipped:
            title += " (%d point%s with an error above 0.5 not in the " \
                "scale)" % (clipped, "s" if clipped > 1 else "")
        ax.set_title(title, fontsize=10)
        if not rs and not here:
            ax.text(0.5, 0.5, "no oblique runs with a ratio", ha="center",
                    va="center", transform=ax.transAxes, color="0.4")
    axes[-1].set_xlabel("inertial number of the zone, $I_{zone}$")

    # the legend in blocks, each under a header line (an empty handle)
    entries = []

    def header(text):
        entries.append((Line2D([], [], ls="none"), text))

    header("colour: system")
    for s in systems_shown:
        label = "system %s" % s
        si = info.get(s) or {}
        if known(si.get("mu1")) or known(si.get("mu2")):
            label += " ($\\mu_1$ = %s, $\\mu_2$ = %s)" % (
                friction(si.get("mu1")), friction(si.get("mu2")))
        entries.append((Line2D([], [], marker="s", ls="none", ms=8,
                               color=sys_colour.get(s, DEM_COLOUR)), label))
    header("fill: the DEM's zone definition")
    entries.append((Line2D([], [], marker="o", ls="none", color="0.3",
                           ms=6), "filled: centre line (u = 0)"))
    entries.append((Line2D([], [], marker="o", ls="none", color="0.3",
                           mfc="w", ms=6, mew=1.2),
                    "open: largest shear rate"))
    if alphas:
        header("shape: interface angle")
        for a in alphas:
            entries.append((Line2D([], [], marker=marker_of[a], ls="none",
                                   color="0.3", ms=6, fillstyle="left",
                                   mfc="0.3", mfcalt="w", mew=1.0),
                            "$\\alpha$ = %g\u00b0" % a))
    if models:
        header("models, centre line")
        for m in models:
            entries.append((Line2D([], [], marker=model_marker[m],
                                   ls="none", color="0.3", ms=6, mew=1.3),
                            m))
    if curves or fallback:
        header("calibration")
    if curves:
        entries.append(((Patch(color=CURVE_COLOUR, alpha=0.25, lw=0),
                         Line2D([], [], color=CURVE_COLOUR, lw=1.5)),
                        "$\\mu_{eff,2}/\\mu_{eff,1}$ $\\pm$ 1 s.e."))
        if extrapolated:
            entries.append((Line2D([], [], color=CURVE_COLOUR, lw=1.5,
                                   ls="--"), "extrapolated"))
        entries.append((Line2D([], [], color=CURVE_COLOUR, lw=2.6),
                        "quasi-static (left edge)"))
    if fallback:
        entries.append((Line2D([], [], marker="_", ls="none", color="0.45",
                               ms=14, mew=1.6), "at the run's $I_{zone}$"))
    handles = [h for h, _ in entries]
    labels = [t for _, t in entries]
    right = 0.77
    fig.tight_layout(rect=(0, 0, right, 1))
    legend = fig.legend(handles=handles, labels=labels, loc="center left",
                        bbox_to_anchor=(right, 0.5), fontsize=8.5,
                        frameon=False, handlelength=2.0, borderaxespad=0.3)
    # the headers: no handle, bold, shifted left over their entries
    for h, t in zip(legend.legend_handles if hasattr(
            legend, "legend_handles") else legend.legendHandles,
            legend.get_texts()):
        if isinstance(h, Line2D) and h.get_marker() in ("None", None, "") \
                and h.get_linestyle() in ("None", "none", ""):
            t.set_fontweight("bold")
            t.set_x(-25)
    save_figure(fig, path)


# ------------------------------------------------------------- Fig. 1

def interface_segment(alpha_deg, offset):
    """The interface's chord of the unit disk: through offset * n, n =
    (cos a, -sin a), along t = (sin a, cos a)."""
    if not (known(alpha_deg) and known(offset)):
        return None
    a, o = math.radians(num(alpha_deg)), num(offset)
    if abs(o) >= 1:
        return None
    n = (math.cos(a), -math.sin(a))
    t = (math.sin(a), math.cos(a))
    h = math.sqrt(1.0 - o * o)
    return ([o * n[0] - h * t[0], o * n[0] + h * t[0]],
            [o * n[1] - h * t[1], o * n[1] + h * t[1]])


def overlays(ax, run, source, measured_interface=False):
    """Interface, exact paths and the refraction points of `source` (the
    run for the DEM, else the model's own)."""
    seg = interface_segment(run.get("alpha_deg"), run.get("offset_over_R"))
    if seg:
        ax.plot(*seg, **INTERFACE_STYLE, zorder=5)
    if measured_interface:
        seg = interface_segment(run.get("interface_alpha_deg"),
                                run.get("interface_offset_over_R"))
        if seg:
            ax.plot(*seg, **MEASURED_INTERFACE_STYLE, zorder=5)
    paths = list(PATH_STYLES.items())
    if measured_interface:
        paths.append(("at_I_zone_measured_interface", MEASURED_PATH_STYLE))
    for which, style in paths:
        p = (run.get("exact_path") or {}).get(which) or {}
        vs = [as_point(v) for v in p.get("vertices_over_R") or []]
        vs = [v for v in vs if v]
        if len(vs) >= 2:
            ax.plot([v[0] for v in vs], [v[1] for v in vs], **style,
                    path_effects=HALO, zorder=6)
    for key, style in (("refraction_point_over_R", "largest"),
                       ("centre_point_over_R", "centre")):
        p = as_point(source.get(key))
        if p:
            ax.plot([p[0]], [p[1]], **POINT_STYLES[style], zorder=7)


def disk_axes(ax, title):
    ax.set_xlim(-1.1, 1.1)
    ax.set_ylim(-1.1, 1.1)
    ax.set_aspect("equal")
    ax.set_xlabel("x / R")
    ax.set_title(title, fontsize=9)
    ax.add_patch(Circle((0, 0), 1.0, fill=False, ec="0.3", lw=0.6,
                        zorder=1))


def draw_spheres(ax, table):
    """Fig. 1b: every sphere at its radius, coloured by material and by
    motion (mean axial velocity over the averaging window)."""
    x, y, r = table["x_over_R"], table["y_over_R"], table["radius_over_R"]
    mat = table.get("material", np.zeros_like(x))
    group = table.get("group", np.zeros_like(x))
    vz = table.get("mean_vz_over_V", np.zeros_like(x))
    keys = np.where(vz > MOVING, "upper",
                    np.where(vz < -MOVING, "lower", "sheared"))
    # spheres.csv numbers the materials 0 (side of A) and 1
    material = np.where(mat == 1, 2, 1)
    colours = np.empty(len(x), dtype=object)
    colours[:] = WALL_COLOUR
    for (m, kind), colour in SPHERE_COLOURS.items():
        colours[(group == 0) & (material == m) & (keys == kind)] = colour
    sel = np.isfinite(x) & np.isfinite(y) & np.isfinite(r)
    # one collection of circles sized in data units (far faster than a
    # patch per sphere)
    common = dict(units="xy", offsets=np.column_stack([x[sel], y[sel]]),
                  facecolors=list(colours[sel]), edgecolors="none")
    try:
        spheres = EllipseCollection(2 * r[sel], 2 * r[sel], 0.0,
                                    offset_transform=ax.transData, **common)
    except TypeError:
        # matplotlib before 3.6 names it transOffset
        spheres = EllipseCollection(2 * r[sel], 2 * r[sel], 0.0,
                                    transOffset=ax.transData, **common)
    ax.add_collection(spheres)
    sel = group != 0
    return int(np.count_nonzero(group == 0)), int(np.count_nonzero(sel))


def rate_map(ax, xs, ys, grid, vmax):
    return ax.pcolormesh(xs, ys, np.ma.masked_invalid(grid), shading="nearest",
                         cmap="magma", vmin=0.0, vmax=vmax, rasterized=True)


def model_grid(directory, run, model):
    """(xs, ys, gamma_dot t_i) of a model's grid, or (None, reason)."""
    path = model.get("grid")
    if not path:
        return None, "no grid"
    scale = num(model.get("shear_rate_scale_ti"))
    if not math.isfinite(scale):
        return None, "no shear_rate_scale_ti"
    full = os.path.join(directory, path)
    if not os.path.exists(full):
        warn("run '%s': %s is missing" % (run["name"], full))
        return None, "grid missing"
    table = read_table(full)
    if table is None or "shear_rate_R_over_V" not in table:
        return None, "grid unreadable"
    xs, ys, g = regular_grid(table, "shear_rate_R_over_V")
    return (xs, ys, g * scale), None


def fig1(directory, run, colours, path):
    """Returns the colour scale's top (gamma_dot t_i) and how it was
    chosen, for the page's caption."""
    run_dir = os.path.join(directory, run["directory"]) \
        if isinstance(run.get("directory"), str) else None
    spheres = fields = None
    if run_dir and os.path.isdir(run_dir):
        if os.path.exists(os.path.join(run_dir, "spheres.csv")):
            spheres = read_table(os.path.join(run_dir, "spheres.csv"))
        if os.path.exists(os.path.join(run_dir, "fields.csv")):
            fields = read_table(os.path.join(run_dir, "fields.csv"))
    elif run_dir:
        warn("run '%s': %s is missing: no spheres, no DEM map"
             % (run["name"], run_dir))
    dem = None
    if fields is not None and "shear_rate_ti" in fields:
        dem = regular_grid(fields, "shear_rate_ti")
    models = run.get("models") or {}
    grids = {m: model_grid(directory, run, models[m]) for m in models}

    rates = dem[2][np.isfinite(dem[2])] if dem else np.array([])
    how = "the DEM's 99th percentile"
    if rates.size == 0:
        rates = np.concatenate([g[0][2][np.isfinite(g[0][2])].ravel()
                                for g in grids.values() if g[0]] or
                               [np.array([])])
        how = "the models' 99th percentile (no DEM map)"
    vmax = float(np.percentile(rates, 99)) if rates.size else float("nan")
    if not (math.isfinite(vmax) and vmax > 0):
        vmax, how = 1.0, "1 (no shear rates to scale by)"

    n = 2 + len(models)
    per_row = min(n, 4)
    rows = (n + per_row - 1) // per_row
    handles = [
        Line2D([], [], **INTERFACE_STYLE, label="interface (set)"),
        Line2D([], [], **MEASURED_INTERFACE_STYLE,
               label="interface (fitted to the spheres)"),
        Line2D([], [], **PATH_STYLES["quasi-static"], path_effects=HALO,
               label="exact path, quasi-static"),
        Line2D([], [], **PATH_STYLES["at_I_zone"], path_effects=HALO,
               label="exact path, at I_zone"),
        Line2D([], [], **POINT_STYLES["largest"],
               label="largest shear rate on the interface"),
        Line2D([], [], **POINT_STYLES["centre"], label="centre line (u = 0)")]
    if isinstance((run.get("exact_path") or {}).get(
            "at_I_zone_measured_interface"), dict):
        handles.insert(4, Line2D([], [], **MEASURED_PATH_STYLE,
                                 path_effects=HALO,
                                 label="exact path, at I_zone, fitted "
                                       "interface"))
    for (m, kind), colour in SPHERE_COLOURS.items():
        handles.append(Line2D([], [], marker="o", ls="none", mfc=colour,
                              mec="none", ms=7,
                              label="material %d, %s" % (m, kind)))
    handles.append(Line2D([], [], marker="o", ls="none", mfc=WALL_COLOUR,
                          mec="none", ms=7, label="wall"))
    # as many legend columns as the figure's width holds, and the height
    # for the legend's rows below the panels
    width = 3.4 * per_row + 0.8
    ncol = max(2, min(7, int(width / 2.0)))
    legend_height = 0.2 + 0.2 * -(-len(handles) // ncol)
    fig, axes = plt.subplots(rows, per_row, squeeze=False,
                             figsize=(width, 3.6 * rows + legend_height))
    axes = [a for row in axes for a in row]
    for ax in axes[n:]:
        ax.set_visible(False)
    ax = axes[0]
    if spheres is not None and {"x_over_R", "y_over_R",
                                "radius_over_R"} <= set(spheres):
        free, wall = draw_spheres(ax, spheres)
        title = "(a) spheres: %d (+ %d wall)" % (free, wall)
    else:
        ax.text(0, -0.5, "no spheres.csv", ha="center", va="center",
                color="0.3")
        title = "(a) spheres"
    disk_axes(ax, title)
    ax.set_ylabel("y / R")
    overlays(ax, run, run, measured_interface=True)

    ax = axes[1]
    mappable = None
    if dem:
        mappable = rate_map(ax, *dem, vmax)
    else:
        ax.text(0, -0.5, "no fields.csv", ha="center", va="center",
                color="0.3")
    disk_axes(ax, "(b) DEM shear rate")
    overlays(ax, run, run)
    for k, m in enumerate(models):
        ax = axes[2 + k]
        g, why = grids[m]
        if g:
            mappable = rate_map(ax, *g, vmax)
        else:
            ax.text(0, -0.5, why, ha="center", va="center", color="0.3")
        disk_axes(ax, "(%s) %s" % (chr(ord("c") + k), m))
        overlays(ax, run, models[m])
    for k, ax in enumerate(axes[:n]):
        if k % per_row:
            ax.set_ylabel("")
            ax.tick_params(labelleft=False)
    bottom = legend_height / fig.get_figheight()
    fig.legend(handles=handles, loc="lower center", ncol=ncol, fontsize=8,
               frameon=False, handlelength=2.2, columnspacing=1.0)
    fig.tight_layout(rect=(0, bottom, 0.93, 1))
    if mappable is not None:
        span = 1.0 - bottom
        cax = fig.add_axes([0.945, bottom + 0.12 * span, 0.012, 0.76 * span])
        fig.colorbar(mappable, cax=cax, extend="max",
                     label="$\\dot\\gamma\\, t_i$")
    save_figure(fig, path)
    return vmax, how


# ------------------------------------------------------------- profiles

def profiles_fig(run, rows, colours, path):
    """False (nothing drawn) where the run has neither profiles nor
    widths."""
    widths = {"DEM": run.get("zone_width_over_d") or {}}
    for m, model in (run.get("models") or {}).items():
        widths[m] = model.get("zone_width_over_d") or {}
    # one panel per station of profiles.csv, keyed by (material, station);
    # the widths are drawn against s on their own, so that their lists'
    # order need not match the profiles' station numbers
    stations = {}
    for r in rows:
        if r["material"] in (1, 2) and r["station"] is not None:
            stations.setdefault((r["material"], r["station"]),
                                r["s_over_R"])
    has_widths = any(isinstance(p, dict) and known(p.get("width"))
                     for w in widths.values() for side in w.values()
                     if isinstance(side, list) for p in side)
    if not stations and not has_widths:
        return False

    def order(key):
        # left to right by s (from A's side to B's), else by number
        s = stations[key]
        return (0, s, key[1]) if math.isfinite(s) else (1, 0.0, key[1])
    per_material = {m: [k for _, k in sorted(
        (key for key in stations if key[0] == m), key=order)]
        for m in (1, 2)}
    ncols = max(len(v) for v in per_material.values())
    fig = plt.figure(figsize=(2.3 * ncols + 4.6, 5.4))
    gs = fig.add_gridspec(2, ncols + 2)
    first = None
    for row, material in enumerate((1, 2)):
        for col, k in enumerate(per_material[material]):
            ax = fig.add_subplot(gs[row, col], sharex=first, sharey=first)
            first = first or ax
            here = [r for r in rows if r["material"] == material
                    and r["station"] == k]
            for src in ["DEM"] + [m for m in colours]:
                pts = sorted((r["n"], r["u"], r["err"]) for r in here
                             if r["source"] == src and math.isfinite(r["n"])
                             and math.isfinite(r["u"]))
                if not pts:
                    continue
                n = np.array([p[0] for p in pts])
                u = np.array([p[1] for p in pts])
                e = np.array([p[2] for p in pts])
                colour = DEM_COLOUR if src == "DEM" else colours[src]
                ax.plot(n, u, "-" if src == "DEM" else "--", color=colour,
                        lw=1.3 if src == "DEM" else 1.1)
                if src == "DEM" and np.isfinite(e).any():
                    ax.fill_between(n, u - e, u + e, where=np.isfinite(e),
                                    color="0.5", alpha=0.35, lw=0)
            if not here:
                ax.text(0.5, 0.5, "no profile", ha="center",
                        transform=ax.transAxes, color="0.4")
            s = stations.get((material, k), float("nan"))
            ax.set_title("material %d, s/R = %s" % (material, fixed(s, 2)),
                         fontsize=8)
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize=7)
            if col == 0:
                ax.set_ylabel("u / V", fontsize=8)
            if row == 1 or not per_material[2]:
                ax.set_xlabel("n / d", fontsize=8)
    if first is not None:
        first.set_ylim(-0.55, 0.55)
    ax = fig.add_subplot(gs[:, ncols:])
    for src, w in widths.items():
        colour = DEM_COLOUR if src == "DEM" else colours.get(src, "0.5")
        for material, marker in ((1, "o"), (2, "s")):
            pts = sorted((num(p.get("s_over_R")), num(p.get("width")),
                          num(p.get("err")))
                         for p in w.get("material%d" % material) or []
                         if isinstance(p, dict))
            pts = [p for p in pts if math.isfinite(p[0])
                   and math.isfinite(p[1])]
            if not pts:
                continue
            if src == "DEM":
                errorbar(ax, [p[0] for p in pts], [p[1] for p in pts],
                         [p[2] for p in pts], "-" + marker, color=colour,
                         ms=5)
            else:
                ax.plot([p[0] for p in pts], [p[1] for p in pts],
                        "--" + marker, color=colour, ms=5, mfc="none")
    ax.axvline(0, **INTERFACE_STYLE)
    ax.set_xlabel("s / R (distance from the interface along the centre "
                  "line)", fontsize=8)
    ax.set_ylabel("zone width / d", fontsize=8)
    ax.set_title("zone width (o material 1, \u25a1 material 2)", fontsize=9)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    handles = [Line2D([], [], color=DEM_COLOUR, lw=1.3,
                      label="DEM (band / bars: standard error)")]
    handles += [Line2D([], [], color=colours[m], ls="--", label=m)
                for m in colours]
    handles.append(Line2D([], [], **INTERFACE_STYLE, label="interface"))
    fig.legend(handles=handles, loc="upper center", fontsize=8,
               ncol=min(len(handles), max(2, int(fig.get_figwidth() / 1.8))),
               frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.35 / fig.get_figheight()))
    save_figure(fig, path)
    return True


# ------------------------------------------------------------- the page

class Doc:
    """The page and its markdown twin, built side by side."""

    def __init__(self):
        self.h, self.m = [], []

    def heading(self, level, text, anchor=None):
        a = ' id="%s"' % html.escape(anchor) if anchor else ""
        self.h.append("<h%d%s>%s</h%d>" % (level, a, html.escape(text),
                                           level))
        self.m.append("\n%s %s\n" % ("#" * level, text))

    def para(self, text_html, text_md):
        self.h.append("<p>%s</p>" % text_html)
        self.m.append(text_md + "\n")

    def raw(self, text_html, text_md=None):
        self.h.append(text_html)
        if text_md is not None:
            self.m.append(text_md)

    def image(self, src, alt, kind, run=None, caption=""):
        attrs = 'src="%s" alt="%s" data-figure="%s"' % (
            html.escape(src), html.escape(alt), kind)
        if run is not None:
            attrs += ' data-run="%s"' % html.escape(run)
        self.h.append("<figure><img %s><figcaption>%s</figcaption></figure>"
                      % (attrs, caption))
        self.m.append("![%s](%s)\n\n%s\n" % (alt, src, strip_tags(caption)))

    def failed(self, kind, run, message):
        """A figure that could not be drawn (a bug): said so on the page;
        the browser check fails on the missing image."""
        attrs = ' data-failed="%s"' % kind
        if run is not None:
            attrs += ' data-run="%s"' % html.escape(run)
        self.h.append('<p class="absent failed"%s>The figure could not be '
                      "drawn: <code>%s</code></p>"
                      % (attrs, html.escape(message)))
        self.m.append("*The figure could not be drawn:* `%s`\n" % message)

    def table(self, header, rows, attrs="", row_classes=None, numeric=()):
        """rows: lists of plain strings or (html, markdown[, class])
        tuples; the columns in `numeric` right-aligned; no header row where
        header is None (markdown needs one: empty)."""
        def cell(c):
            if not isinstance(c, tuple):
                c = (html.escape(str(c)), str(c))
            return c if len(c) == 3 else c + (None,)
        width = len(header) if header else max(len(r) for r in rows)
        out = ["<table%s>" % attrs]
        if header:
            out.append("<thead><tr>")
            out += ['<th class="num">%s</th>' % html.escape(h)
                    if k in numeric else "<th>%s</th>" % html.escape(h)
                    for k, h in enumerate(header)]
            out.append("</tr></thead>")
        out.append("<tbody>")
        md = ["| " + " | ".join(md_cell(h) for h in header or
                                [""] * width) + " |",
              "|" + "---|" * width]
        for k, r in enumerate(rows):
            cls = (row_classes or {}).get(k)
            out.append('<tr class="%s">' % cls if cls else "<tr>")
            cells = [cell(c) for c in r]
            for k, c in enumerate(cells):
                cls = " ".join(x for x in (c[2], "num" if k in numeric
                                           else None) if x)
                out.append('<td class="%s">%s</td>' % (cls, c[0]) if cls
                           else "<td>%s</td>" % c[0])
            out.append("</tr>")
            md.append("| " + " | ".join(md_cell(c[1]) for c in cells) + " |")
        out.append("</tbody></table>")
        self.h.append("".join(out))
        self.m.append("\n".join(md) + "\n")


def strip_tags(text):
    return html.unescape(re.sub(r"<[^>]+>", "", text))


def md_cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


CSS = """
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1320px;
       padding: 0 1em; color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { border-bottom: 1px solid #bbb; padding-bottom: 0.2em; margin-top: 2em; }
h3 { margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.88em; }
th, td { border: 1px solid #aaa; padding: 0.2em 0.5em; text-align: left; }
th { background: #eee; }
td.num, th.num { text-align: right; }
td.num { white-space: nowrap; }
tr.pass td.verdict { background: #c7e9c0; color: #00441b; font-weight: bold; }
tr.fail td.verdict { background: #fcbba1; color: #67000d; font-weight: bold; }
tr.undecided td.verdict { background: #eee; color: #555; }
tr.significant td { font-weight: bold; }
.count span { padding: 0.1em 0.5em; border-radius: 3px; margin-right: 0.4em; }
.count .pass { background: #c7e9c0; } .count .fail { background: #fcbba1; }
.count .undecided { background: #eee; }
figure { margin: 0.8em 0; }
img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.88em; color: #444; max-width: 70em; }
pre { background: #f6f6f6; border: 1px solid #ccc; padding: 0.6em;
      overflow-x: auto; font-size: 0.85em; }
.meta td { text-align: left; }
.absent { color: #777; font-style: italic; }
nav ul { columns: 3; font-size: 0.9em; }
"""

# the browser check (tests/validation/check_page.py) reads what these
# record: the page's script errors and console errors from the start (in
# <head>), and on the body, once every image has loaded or failed, the
# images and those errors
HEAD_SCRIPT = """<script>
window.pageErrors = [];
window.addEventListener('error', function (e) {
  if (e.target && e.target !== window && e.target.tagName) return;
  window.pageErrors.push(String(e.message || e));
}, true);
(function () {
  var original = console.error;
  console.error = function () {
    window.pageErrors.push(Array.prototype.join.call(arguments, ' '));
    return original.apply(console, arguments);
  };
})();
</script>"""
LOAD_SCRIPT = """<script>
window.addEventListener('load', function () {
  var images = document.images, loaded = 0, failed = [];
  for (var i = 0; i < images.length; i++) {
    var im = images[i];
    if (im.complete && im.naturalWidth > 0) loaded++;
    else failed.push(im.getAttribute('src'));
  }
  document.body.setAttribute('data-images-loaded',
                             loaded + '/' + images.length);
  document.body.setAttribute('data-images-failed', JSON.stringify(failed));
  document.body.setAttribute('data-console-errors',
                             JSON.stringify(window.pageErrors || []));
});
</script>"""


FIG2_CAPTION = (
    "Per system (rows): phi1, phi2 and sin phi1 / sin phi2 against the "
    "interface angle alpha. Black: DEM with standard errors (filled "
    "circles: largest shear rate on the interface; open squares: centre "
    "line). Open coloured markers: the models, same shapes. Grey lines: the "
    "exact path's angles and the calibrated ratio mu_eff2/mu_eff1, solid "
    "with the quasi-static laws, dashed with the laws at each run's I_zone. "
    "Markers are shifted a little in alpha to stay apart. The ratio is "
    "omitted at alpha = 0 (0/0).")
RATIO_CAPTION = (
    "sin phi1 / sin phi2 against the zone's inertial number I_zone (log "
    "scale) for every run at alpha &gt; 0, one panel per pair of frictions "
    "(the systems that share it). Colour: the system; filled markers: the "
    "centre line (u = 0), open markers: the largest shear rate on the "
    "interface (the paper's definition), with standard errors propagated "
    "from the angles' block errors; marker shape: the interface angle "
    "alpha; small markers of the same colour (white halo): the models' "
    "centre-line ratios. %s Runs at nearly the same I are spread a little "
    "along I so that their bars stay apart, a run's two definitions side by "
    "side. Snell's law with the calibrated laws holds where the markers "
    "lie on the curve, whatever alpha; a trend with alpha at one I, or a "
    "systematic offset from the curve, is what the DEM adds.")
RATIO_CURVE_TEXT = (
    "Black line and grey band: the calibrated ratio mu_eff(mu2, I) / "
    "mu_eff(mu1, I) and its &plusmn;1 standard error, solid where the "
    "calibration's points cover I for both materials, dashed (lighter "
    "band) where the laws are extrapolated; the tick at the left edge: the "
    "quasi-static ratio (I &rarr; 0).")
RATIO_NO_CURVE_TEXT = (
    "Grey bars: the calibrated ratio at each run's I_zone (report.json has "
    "no calibration.ratio_curves).")
COMPARISONS_TEXT = (
    "Each run's centre-line sin phi1 / sin phi2 against the run of the "
    "reference set-up at the same frictions and angle, and what tells the "
    "two apart. Difference: run &minus; reference, with the combined "
    "standard error; in standard errors and in %% of the reference's "
    "ratio. Bold: beyond %s standard errors (the campaign's Sigmas).")
FIG3_CAPTION = (
    "Effective friction mu_eff against the microscopic friction mu: one "
    "curve per calibration curve (black: quasi-static, colours: at fixed "
    "inertial number), crosses: the plane-shear points with their standard "
    "errors, red dotted lines and circles: the materials used in the "
    "campaign.")
FIG1_CAPTION = (
    "(a) The spheres at the end, axial projection, at their radius: "
    "material 1 (side of A) yellow/brown, material 2 blue; light: moving "
    "with the upper wall half (mean axial velocity over the window &gt; "
    "V/4), medium: with the lower half (&lt; &minus;V/4), dark: sheared (in "
    "between); grey: wall spheres. (b) The DEM's coarse-grained shear rate "
    "(valid nodes only), (c&hellip;) each model's, all in units of 1/t_i on "
    "one linear colour scale from 0 to %s = %s (brighter: faster); a "
    "model's narrow zone exceeds it (saturated). Red line: the interface as "
    "set (dotted on (a): fitted to the spheres); cyan lines: the exact path "
    "(solid: quasi-static, dashed: at I_zone, dotted on (a): at I_zone for "
    "the fitted interface); cyan circle: largest shear "
    "rate on the interface, green square: centre-line crossing, each panel "
    "its own source's.")
PROFILES_CAPTION = (
    "Left: the velocity u/V across the zone along the normal of the centre "
    "line (n in grain diameters, towards the upper wall) at each station, "
    "material 1 (top) and 2 (bottom); black: DEM with its standard error as "
    "a band, dashed: the models. Right: the zone width in d against the "
    "station's distance s from the interface along the centre line (s &gt; "
    "0 towards B).")


def verdict_class(v):
    p = v.get("pass")
    if p is True:
        return "pass"
    if p is False:
        return "fail"
    return "undecided"


def ratio_cell(phi1, e1, phi2, e2, zero):
    if zero:
        return DASH
    r, e = sin_ratio(phi1, e1, phi2, e2)
    return pm(r, e)


def report_comparisons(report):
    """The `comparisons` objects, or None where report.json has none (an
    older report); a malformed entry is left out with a warning."""
    c = report.get("comparisons")
    if c is None:
        return None
    if not isinstance(c, list):
        warn("report.json: 'comparisons' is not a list: left out")
        return None
    bad = [k for k, x in enumerate(c) if not isinstance(x, dict)]
    if bad:
        warn("report.json: comparisons %s are not objects: left out"
             % ", ".join(str(k) for k in bad))
    return [x for x in c if isinstance(x, dict)]


def run_link(name, figures):
    """A table cell: the run's name, linked to its section if it has one."""
    if not isinstance(name, str) or not name:
        return DASH
    target = figures.get(name)
    if target:
        return ('<a href="#run-%s">%s</a>' % (html.escape(target["safe"]),
                                              html.escape(name)), name)
    return (html.escape(name), name)


def comparisons_table(d, comparisons, figures, tol):
    d.heading(2, "Comparisons", "comparisons-section")
    limit = num(tol.get("sigmas"))
    limit = limit if math.isfinite(limit) and limit > 0 else 3.0
    text = COMPARISONS_TEXT % ("%g" % limit)
    d.para(text, strip_tags(text))
    rows, classes = [], {}
    for k, c in enumerate(comparisons):
        diff, diff_err, sig, pct = difference(
            c.get("ratio"), c.get("ratio_err"), c.get("reference_ratio"),
            c.get("reference_ratio_err"))
        diff = given_or(c.get("difference"), diff)
        diff_err = given_or(c.get("difference_err"), diff_err)
        sig = given_or(c.get("difference_sigmas"), sig)
        pct = given_or(c.get("difference_percent"), pct)
        what = c.get("differs_in")
        if isinstance(what, list):
            what = "; ".join(str(x) for x in what) or DASH
        elif not isinstance(what, str) or not what:
            what = DASH
        if math.isfinite(sig) and abs(sig) > limit:
            classes[k] = "significant"
        rows.append([run_link(c.get("run"), figures),
                     run_link(c.get("reference"), figures), what,
                     pm(c.get("ratio"), c.get("ratio_err")),
                     pm(c.get("reference_ratio"),
                        c.get("reference_ratio_err")),
                     pm(diff, diff_err), fixed(sig, 1), fixed(pct, 1)])
    header = ["run", "reference", "differs in", "ratio",
              "reference ratio", "difference", "difference (std. errors)",
              "difference (%)"]
    d.table(header, rows, attrs=' id="comparisons"', row_classes=classes,
            numeric={3, 4, 5, 6, 7})
    if not comparisons:
        d.raw('<p class="absent">no comparisons: no run differs from the '
              "reference set-up at the frictions and angle of one of its "
              "runs</p>", "*no comparisons*\n")


def runs_overview(d, runs, figures):
    """The runs at a glance: the centre-line ratio against the calibrated
    one, against the fitted interface, and the set-up variants."""
    any_variant = any(variants(r) for r in runs)
    any_measured = any(measured_interface(r) for r in runs)
    text = ("The runs at a glance: the DEM's centre-line sin phi1 / sin "
            "phi2 against the calibrated ratio at I_zone (the difference in "
            "combined standard errors and in %% of the calibrated ratio)%s%s."
            % (", and the same with the angles measured against the "
               "interface fitted to the spheres" if any_measured else "",
               "; the set-up variant: how the run differs from the default "
               "set-up (friction mixing %s, wall roughness %s, preparation "
               "%s)" % tuple(v[2] for v in VARIANTS) if any_variant else ""))
    if any(isinstance(r.get("centre_sin_ratio_drift"), dict) for r in runs):
        text += (" The drift is the change of the centre-line ratio across "
                 "the averaging window: the least-squares line through the "
                 "blocks' ratios, from the first block to the last, with the "
                 "error of its slope (n - 2 degrees of freedom: with 4 blocks "
                 "a rough error).")
    d.para(html.escape(text), text)
    header = ["run", "system", "alpha (deg)", "I zone", "centre ratio",
              "calibrated at I zone", "difference (std. errors)",
              "difference (%)"]
    if any_measured:
        header += ["centre ratio, fitted interface",
                   "its difference (std. errors)"]
    any_drift = any(isinstance(r.get("centre_sin_ratio_drift"), dict)
                    for r in runs)
    if any_drift:
        header += ["drift across the window", "drift (std. errors)"]
    if any_variant:
        header.append("set-up variant")
    rows = []
    for r in runs:
        ratio, err = dem_ratio(r, "centre")
        sig, pct = centre_vs_expected(r)
        row = [run_link(r["name"], figures), str(r.get("system") or DASH),
               fmt(r.get("alpha_deg")), fmt(r.get("I_zone")),
               pm(ratio, err), pm(r.get("ratio_expected_at_I"),
                                  r.get("ratio_expected_at_I_err")),
               fixed(sig, 1), fixed(pct, 1)]
        if any_measured:
            mr, me, msig, _ = measured_centre_ratio(r)
            row += [pm(mr, me), fixed(msig, 1)]
        if any_drift:
            dr = r.get("centre_sin_ratio_drift")
            dr = dr if isinstance(dr, dict) else {}
            row += [pm(num(dr.get("change")), num(dr.get("change_err"))),
                    fixed(num(dr.get("change_sigmas")), 1)]
        if any_variant:
            row.append(", ".join(variants(r)))
        rows.append(row)
    d.table(header, rows, attrs=' id="runs-overview"',
            numeric=set(range(2, len(header) - (1 if any_variant else 0))))


def interface_facts(run):
    """The lines of a run's facts on its interfaces: set, before and after
    the shear."""
    out = []
    before = run.get("interface_before_shear")
    if isinstance(before, dict):
        source = before.get("source")
        out.append("interface before the shear: alpha = %s deg, offset = %s "
                   "R, misclassified spheres: %s%s%s" % (
                       fmt(before.get("alpha_deg")),
                       fmt(before.get("offset_over_R")),
                       fixed(before.get("misclassified"), 0),
                       ", against %s for the set interface"
                       % fixed(before["misclassified_nominal"], 0)
                       if "misclassified_nominal" in before else "",
                       " (%s)" % source if isinstance(source, str) and source
                       else ""))
    m = measured_interface(run)
    after = "interface after the shear (fitted to the spheres at the end):"\
        " alpha = %s deg, offset = %s R" % (
            fmt(given_or(m.get("alpha_deg"), run.get("interface_alpha_deg"))),
            fmt(given_or(m.get("offset_over_R"),
                         run.get("interface_offset_over_R"))))
    if "interface_misclassified" in run:
        after += " (misclassified spheres: %s, against %s for the set " \
            "interface)" % (fixed(run.get("interface_misclassified"), 0),
                            fixed(run.get("interface_misclassified_nominal"),
                                  0))
    out.append(after)
    if at_zero_alpha(run):
        # no ratio at normal incidence (0/0)
        v = variants(run)
        return out + (["set-up variant: " + ", ".join(v)] if v else [])
    sig, pct = centre_vs_expected(run)
    ratio, err = dem_ratio(run, "centre")
    line = "centre-line ratio %s against the calibrated %s at I_zone: %s " \
        "std. errors, %s %%" % (pm(ratio, err),
                                pm(run.get("ratio_expected_at_I"),
                                   run.get("ratio_expected_at_I_err")),
                                fixed(sig, 1), fixed(pct, 1))
    if m:
        mr, me, msig, mpct = measured_centre_ratio(run)
        line += "; against the fitted interface %s: %s std. errors, %s %%" \
            % (pm(mr, me), fixed(msig, 1), fixed(mpct, 1))
        if isinstance(m.get("centre_errors_from"), str) \
                and m["centre_errors_from"]:
            line += " (its errors: %s)" % m["centre_errors_from"]
    out.append(line)
    v = variants(run)
    if v:
        out.append("set-up variant: " + ", ".join(v))
    return out


def page(report, directory, figures, errors, colours):
    """The page and its markdown; figures: per run what run_figures
    returned, errors: the figures of the whole report that failed."""
    d = Doc()
    campaign = report.get("campaign") or {}
    machine = report.get("machine") or {}
    calibration = report.get("calibration") or {}
    tol = report.get("tolerances") or {}
    runs = report["runs"]
    name = campaign.get("name") or DASH
    d.heading(1, "shearzone validate: %s" % name)
    meta = [("campaign", campaign.get("name")),
            ("campaign file", campaign.get("file")),
            ("revision", report.get("revision")),
            ("machine", ", ".join(str(x) for x in (
                machine.get("hostname"),
                "%s CPUs" % machine.get("cpus")
                if machine.get("cpus") is not None else None,
                machine.get("os")) if x)),
            ("shearzone on the machine", machine.get("shearzone")),
            ("calibration table", calibration.get("table")),
            ("tolerances", ", ".join(
                "%s = %s" % (k, "%g" % v if isinstance(v, (int, float))
                             and not isinstance(v, bool) else v)
                for k, v in tol.items())),
            ("runs", str(len(runs)))]
    d.table(None, [(k, (html.escape(str(v)) if v not in (None, "")
                        else DASH, str(v) if v not in (None, "")
                        else DASH)) for k, v in meta],
            attrs=' class="meta"')

    guide = [
        "<b>Angles.</b> phi1 and phi2 are the angles of the shear zone to "
        "the interface normal in material 1 (the side of the cut point A "
        "= (-R, 0)) and material 2, from the straight lines A &ndash; "
        "refraction point &ndash; B; alpha is the interface's tilt to the "
        "cut plane's normal.",
        "<b>Two definitions of the refraction point.</b> <i>Largest shear "
        "rate</i> (circles): the point of the interface where the shear "
        "rate is largest (the paper's definition). <i>Centre line</i> "
        "(squares): where the zone's centre line u = 0 crosses the "
        "interface.",
        "<b>Ratio.</b> sin phi1 / sin phi2 (Snell's law: = mu_eff2 / "
        "mu_eff1); its error is propagated from the angles' errors; at "
        "alpha = 0 it is 0/0 and not shown. <i>Expected</i>: mu_eff2 / "
        "mu_eff1 of the calibrated laws, at the zone's inertial number "
        "I_zone and quasi-static.",
        "<b>Interfaces.</b> The interface as set (the campaign's alpha "
        "and offset); before the shear, the materials' boundary as the "
        "spheres were assigned or fitted to them at the start of the "
        "shear; after it, the line fitted to the spheres' material "
        "boundary at the end of the run. The centre line's angles and "
        "ratio are also given against the fitted line's normal, at the "
        "point where the centre line crosses it.",
        "<b>Exact path.</b> The zero-width path of least integrated "
        "mu_eff (Snell's law exactly) with the quasi-static laws and with "
        "the laws at I_zone.",
        "<b>Models.</b> Continuum solutions with the calibrated laws "
        "(their names); DEM values carry standard errors of block means, "
        "models none.",
        "<b>Zone width.</b> At each station, a point of the centre line "
        "A &ndash; P &ndash; B (P: the DEM's centre-line crossing) at a "
        "fraction of its segment from P, s its signed distance from P "
        "(&lt; 0 in material 1): the distance between the velocity levels "
        "u = &minus;V/4 and +V/4 (25 % and 75 % of the walls' jump) along "
        "the segment's normal, in grain diameters d; the same definition "
        "for the DEM and every model; DEM errors from the window's blocks. "
        "A model's width below its sampling grid's spacing is the grid's.",
        "<b>Verdicts.</b> Difference in standard errors: (model &minus; "
        "DEM) / sqrt(err_DEM&sup2; + err_model&sup2;); in percent: 100 "
        "(model &minus; DEM) / |DEM|. Pass: within the tolerance in "
        "standard errors, or in percent where the DEM value has no error; "
        "the velocity RMS (in V) below its tolerance. &ldquo;%s&rdquo;: "
        "not available." % DASH]
    d.raw("<h2>Reading guide</h2><ul>%s</ul>"
          % "".join("<li>%s</li>" % g for g in guide),
          "\n## Reading guide\n\n" + "".join(
              "* %s\n" % strip_tags(g.replace("<b>", "**").replace(
                  "</b>", "**")) for g in guide))
    comparisons = report_comparisons(report)
    contents = [("verdicts", "Verdicts"), ("fig2", "Angles against alpha "
                                           "(Fig. 2)"),
                ("fig-ratio-I", "Ratio against the inertial number")]
    if comparisons is not None:
        contents.append(("comparisons-section", "Comparisons"))
    contents += [("fig3", "Calibration (Fig. 3)"), ("runs", "Runs")]
    contents += [("run-" + figures[r["name"]]["safe"], r["name"])
                 for r in runs]
    contents.append(("setup", "Set-up"))
    d.raw("<nav><ul>%s</ul></nav>" % "".join(
        '<li><a href="#%s">%s</a></li>' % (html.escape(a), html.escape(t))
        for a, t in contents))

    # verdicts
    verdicts = [v for v in all_verdicts(report) if isinstance(v, dict)]
    counts = {"pass": 0, "fail": 0, "undecided": 0}
    for v in verdicts:
        counts[verdict_class(v)] += 1
    d.heading(2, "Verdicts", "verdicts-section")
    d.raw('<p class="count"><b>%d verdicts:</b> <span class="pass">%d '
          'pass</span><span class="fail">%d fail</span><span '
          'class="undecided">%d undecided</span></p>'
          % (len(verdicts), counts["pass"], counts["fail"],
             counts["undecided"]),
          "**%d verdicts:** %d pass, %d fail, %d undecided\n"
          % (len(verdicts), counts["pass"], counts["fail"],
             counts["undecided"]))
    rows, classes = [], {}
    for k, v in enumerate(verdicts):
        run = v.get("run")
        run_cell = DASH
        if isinstance(run, str):
            target = figures.get(run)
            run_cell = ('<a href="#run-%s">%s</a>'
                        % (html.escape(target["safe"]), html.escape(run))
                        if target else html.escape(run), run)
        cls = verdict_class(v)
        classes[k] = cls
        word = {"pass": "pass", "fail": "FAIL", "undecided": DASH}[cls]
        rows.append([run_cell, (html.escape(str(v.get("quantity") or DASH)),
                                str(v.get("quantity") or DASH)),
                     pm(v.get("dem"), v.get("dem_err")),
                     str(v.get("model") or DASH),
                     pm(v.get("value"), v.get("value_err")),
                     fixed(v.get("difference_sigmas"), 1),
                     fixed(v.get("difference_percent"), 1),
                     (word, word, "verdict")])
    header = ["run", "quantity", "DEM", "model", "model value",
              "difference (std. errors)", "difference (%)", "result"]
    d.table(header, rows, attrs=' id="verdicts"', row_classes=classes,
            numeric={2, 4, 5, 6})
    if not verdicts:
        d.raw('<p class="absent">no verdicts</p>', "*no verdicts*\n")

    # Fig. 2 and 3
    d.heading(2, "Angles against alpha (Fig. 2)", "fig2")
    if "fig2" in errors:
        d.failed("fig2", None, errors["fig2"])
    else:
        d.image("fig2.png", "phi1, phi2 and sin phi1 / sin phi2 against "
                "alpha", "fig2", caption=FIG2_CAPTION)
    d.heading(2, "Ratio against the inertial number", "fig-ratio-I")
    if "ratio_vs_I" in errors:
        d.failed("ratio_vs_I", None, errors["ratio_vs_I"])
    else:
        d.image(RATIO_FIGURE, "sin phi1 / sin phi2 against I_zone",
                "ratio_vs_I", caption=RATIO_CAPTION % (
                    RATIO_CURVE_TEXT if ratio_curves(report)
                    else RATIO_NO_CURVE_TEXT))
    if comparisons is not None:
        comparisons_table(d, comparisons, figures, tol)
    d.heading(2, "Calibration (Fig. 3)", "fig3")
    if "fig3" in errors:
        d.failed("fig3", None, errors["fig3"])
    else:
        d.image("fig3.png", "mu_eff against mu", "fig3",
                caption=FIG3_CAPTION)

    # per run
    d.heading(2, "Runs", "runs")
    runs_overview(d, runs, figures)
    for run in runs:
        f = figures[run["name"]]
        d.heading(3, run["name"], "run-" + f["safe"])
        zero = at_zero_alpha(run)
        facts = [
            "system %s (mu1 = %s, mu2 = %s), alpha = %s deg, offset = %s R"
            % (run.get("system") or DASH, friction(run.get("mu1")),
               friction(run.get("mu2")), fmt(run.get("alpha_deg")),
               fmt(run.get("offset_over_R"))),
            "I_zone = %s (target %s); expected ratio %s at I_zone, %s "
            "quasi-static%s" % (
                fmt(run.get("I_zone")), fmt(run.get("I_target")),
                pm(run.get("ratio_expected_at_I"),
                   run.get("ratio_expected_at_I_err")),
                fmt(run.get("ratio_expected_quasi_static")),
                " (the calibration is EXTRAPOLATED here)"
                if run.get("calibration_extrapolated") is True else ""),
            "zone friction: material 1 %s (calibrated at the zone's I: %s), "
            "material 2 %s (%s)" % (
                pm(run.get("zone_friction1"), run.get("zone_friction1_err")),
                fmt(run.get("friction1_expected_at_zone_I")),
                pm(run.get("zone_friction2"), run.get("zone_friction2_err")),
                fmt(run.get("friction2_expected_at_zone_I"))),
            "steady: %s" % {True: "yes", False: "NO"}.get(run.get("steady"),
                                                          DASH)]
        facts += interface_facts(run)
        directory_link = run.get("directory")
        link_html = link_md = ""
        if isinstance(directory_link, str):
            missing = "" if os.path.isdir(os.path.join(
                directory, directory_link)) else " (missing)"
            link_html = ' &middot; DEM output: <a href="%s">%s</a>%s' % (
                html.escape(directory_link), html.escape(directory_link),
                missing)
            # CommonMark's <...> destination allows parentheses and spaces
            link_md = " · DEM output: [%s](<%s>)%s" % (
                directory_link, directory_link, missing)
        mine = [v for v in all_verdicts(report) if isinstance(v, dict)
                and v.get("run") == run["name"]]
        if mine:
            facts.append("verdicts: %d pass, %d fail, %d undecided" % tuple(
                sum(verdict_class(v) == c for v in mine)
                for c in ("pass", "fail", "undecided")))
        d.para("<br>".join(html.escape(x) for x in facts) + link_html,
               "  \n".join(facts) + link_md)
        header = ["source", "phi1", "phi2", "sin ratio", "centre phi1",
                  "centre phi2", "centre sin ratio", "refraction point / R",
                  "centre point / R", "u rms / V"]
        rows = [["DEM", pm(run.get("phi1_deg"), run.get("phi1_err")),
                 pm(run.get("phi2_deg"), run.get("phi2_err")),
                 pm(*dem_ratio(run, "largest")),
                 pm(run.get("centre_phi1_deg"), run.get("centre_phi1_err")),
                 pm(run.get("centre_phi2_deg"), run.get("centre_phi2_err")),
                 pm(*dem_ratio(run, "centre")),
                 point_text(run.get("refraction_point_over_R")),
                 point_text(run.get("centre_point_over_R")), DASH]]
        measured = measured_interface(run)
        if measured:
            mr, me, _, _ = measured_centre_ratio(run)
            rows.append(["DEM, against the fitted interface", DASH, DASH,
                         DASH, pm(measured.get("centre_phi1_deg"),
                                  measured.get("centre_phi1_err")),
                         pm(measured.get("centre_phi2_deg"),
                            measured.get("centre_phi2_err")),
                         pm(mr, me), DASH,
                         point_text(measured.get("centre_point_over_R")),
                         DASH])
        paths = (run.get("exact_path") or {})
        for which in ("quasi-static", "at_I_zone",
                      "at_I_zone_measured_interface"):
            p = paths.get(which)
            if which == "at_I_zone_measured_interface":
                # the fitted interface's exact path: interface_measured's
                # angles where given, else exact_path's
                p = dict(p) if isinstance(p, dict) else {}
                for k in (1, 2):
                    if known(measured.get("exact_phi%d_deg" % k)):
                        p["phi%d_deg" % k] = measured["exact_phi%d_deg" % k]
                if not p:
                    continue
                label = "exact path, at I zone, fitted interface"
            else:
                label = "exact path, " + which.replace("_", " ")
            if isinstance(p, dict):
                vs = p.get("vertices_over_R") or []
                rows.append([label,
                             fixed(p.get("phi1_deg"), 2),
                             fixed(p.get("phi2_deg"), 2),
                             ratio_cell(p.get("phi1_deg"), 0,
                                        p.get("phi2_deg"), 0, zero),
                             DASH, DASH, DASH,
                             point_text(vs[1] if len(vs) == 3 else None),
                             DASH, DASH])
        for m, model in (run.get("models") or {}).items():
            rows.append([m, fixed(model.get("phi1_deg"), 2),
                         fixed(model.get("phi2_deg"), 2),
                         fmt(model_ratio(model, "largest", zero)),
                         fixed(model.get("centre_phi1_deg"), 2),
                         fixed(model.get("centre_phi2_deg"), 2),
                         fmt(model_ratio(model, "centre", zero)),
                         point_text(model.get("refraction_point_over_R")),
                         point_text(model.get("centre_point_over_R")),
                         fmt(model.get("velocity_rms_over_V"))])
        d.table(header, rows, numeric=set(range(1, 10)))
        vmax, how = f["scale"]
        if "fig1" in f["errors"]:
            d.failed("fig1", run["name"], f["errors"]["fig1"])
        else:
            d.image(f["fig1"], "spheres and shear-rate maps of "
                    + run["name"], "fig1", run=run["name"],
                    caption=FIG1_CAPTION % (how, fmt(vmax)))
        if "profiles" in f["errors"]:
            d.failed("profiles", run["name"], f["errors"]["profiles"])
        elif f["profiles"]:
            d.image(f["profiles"], "velocity profiles of " + run["name"],
                    "profiles", run=run["name"], caption=PROFILES_CAPTION)
        else:
            d.raw('<p class="absent" data-absent="profiles" data-run="%s">'
                  "no velocity profiles or zone widths for this run</p>"
                  % html.escape(run["name"]),
                  "*no velocity profiles or zone widths for this run*\n")

    # set-up
    d.heading(2, "Set-up", "setup")
    header = ["run", "system", "mu1", "mu2", "alpha (deg)", "offset / R",
              "R / r_min", "L / r_min", "particles", "engine", "I target",
              "I zone", "revision", "wall time (s)", "steps", "steady"]
    # the variants' columns where any run names one
    shown = [key for key, _, _ in VARIANTS
             if any(isinstance(r.get(key), str) for r in runs)]
    if shown:
        header.append(" / ".join(
            {"friction_mixing": "friction mixing",
             "wall_roughness": "wall roughness",
             "preparation": "preparation"}[k] for k in shown))
    groups = any(known(r.get("group")) for r in runs)
    if groups:
        header.append("group")
    rows = []
    for r in runs:
        rows.append([r["name"], str(r.get("system") or DASH),
                     friction(r.get("mu1")), friction(r.get("mu2")),
                     fmt(r.get("alpha_deg")), fmt(r.get("offset_over_R")),
                     fixed(r.get("R_over_Rmin"), 1),
                     fixed(r.get("length_over_Rmin"), 1),
                     fixed(r.get("particles"), 0),
                     str(r.get("engine") or DASH), fmt(r.get("I_target")),
                     fmt(r.get("I_zone")), str(r.get("revision") or DASH),
                     fixed(r.get("wall_seconds"), 0),
                     fixed(r.get("steps"), 0),
                     {True: "yes", False: "no"}.get(r.get("steady"), DASH)]
                    + ([" / ".join(r[k] if isinstance(r.get(k), str)
                                   and r[k] else DASH for k in shown)]
                       if shown else [])
                    + ([fixed(r.get("group"), 0)] if groups else []))
    d.table(header, rows, numeric={2, 3, 4, 5, 6, 7, 8, 11, 13, 14})
    params = campaign.get("parameters")
    title = "Campaign parameters"
    if campaign.get("file"):
        title += " (%s)" % campaign["file"]
    d.heading(3, title, "parameters")
    if isinstance(params, str) and params:
        d.raw("<pre>%s</pre>" % html.escape(params),
              "```\n%s\n```\n" % params.rstrip("\n"))
    else:
        d.raw('<p class="absent">not given</p>', "*not given*\n")

    body = "\n".join(d.h)
    page_html = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta "
                 "charset=\"utf-8\"><title>shearzone validate: %s</title>"
                 "<style>%s</style>%s</head>\n<body>\n%s\n%s\n</body>"
                 "</html>\n" % (html.escape(name), CSS, HEAD_SCRIPT, body,
                                LOAD_SCRIPT))
    return page_html, "\n".join(d.m)


# ------------------------------------------------------------- main

def failure(e):
    """A figure's exception for the page, its traceback on stderr."""
    warn("".join(traceback.format_exception(e)).rstrip())
    plt.close("all")
    return "".join(traceback.format_exception_only(e)).strip()


def report_figure(job):
    """One of the report's own figures (in a worker process): (its key,
    None or the error for the page)."""
    kind, directory, report, colours = job
    try:
        if kind == "fig2":
            fig2(report, colours, os.path.join(directory, "fig2.png"))
        elif kind == "fig3":
            fig3(report.get("calibration") or {},
                 os.path.join(directory, "fig3.png"))
        elif kind == "ratio_vs_I":
            ratio_fig(report, colours, os.path.join(directory, RATIO_FIGURE))
        else:
            raise ValueError("no figure '%s'" % kind)
    except Exception as e:  # a bug or unforeseen data: the page goes on
        return kind, failure(e)
    return kind, None


REPORT_FIGURES = ("fig2", "ratio_vs_I", "fig3")


def run_figures(job):
    """One run's Fig. 1 and profiles figure (in a worker process): the
    file names drawn (None: not drawn), the colour scale, the errors."""
    directory, run, rows, colours, safe = job
    f = {"safe": safe, "fig1": None, "profiles": None,
         "scale": (float("nan"), DASH), "errors": {}}
    name = "fig1_%s.png" % safe
    try:
        f["scale"] = fig1(directory, run, colours,
                          os.path.join(directory, name))
        f["fig1"] = name
    except Exception as e:  # a bug or unforeseen data: the page goes on
        f["errors"]["fig1"] = failure(e)
    name = "profiles_%s.png" % safe
    try:
        if profiles_fig(run, rows, colours, os.path.join(directory, name)):
            f["profiles"] = name
    except Exception as e:
        f["errors"]["profiles"] = failure(e)
    return f


def workers(jobs):
    try:
        cpus = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cpus = os.cpu_count() or 1
    return max(1, min(jobs, cpus, 8))


def main(directory):
    try:
        report = load_report(directory)
    except ReportError as e:
        print("validation_report: error: %s" % e, file=sys.stderr)
        return 1
    profiles = load_profiles(directory)
    names = [r["name"] for r in report["runs"]]
    safe = safe_names(names)
    colours = {m: MODEL_COLOURS[k % len(MODEL_COLOURS)]
               for k, m in enumerate(model_names(report, profiles))}
    unknown = set(profiles) - set(names)
    if unknown:
        warn("profiles.csv has runs that report.json lacks: %s"
             % ", ".join(sorted(unknown)))

    # the report's figures and the runs' (most of the time) in parallel
    report_jobs = [(kind, directory, report, colours)
                   for kind in REPORT_FIGURES]
    jobs = [(directory, run, profiles.get(run["name"], []), colours,
             safe[run["name"]]) for run in report["runs"]]
    n = workers(len(jobs) + len(report_jobs))
    results = drawn = None
    if n > 1:
        try:
            with ProcessPoolExecutor(n) as pool:
                pending = [pool.submit(report_figure, job)
                           for job in report_jobs]
                results = list(pool.map(run_figures, jobs))
                drawn = [f.result() for f in pending]
        except (OSError, BrokenProcessPool) as e:
            warn("no worker processes (%s): drawing one figure at a time"
                 % e)
            results = drawn = None
    if drawn is None:
        drawn = [report_figure(job) for job in report_jobs]
    if results is None:
        results = [run_figures(job) for job in jobs]
    errors = {kind: error for kind, error in drawn if error}
    figures = dict(zip(names, results))
    page_html, page_md = page(report, directory, figures, errors, colours)
    write_text(os.path.join(directory, "report.md"), page_md)
    write_text(os.path.join(directory, "index.html"), page_html)
    failed = list(errors) + ["%s of run '%s'" % (k, name)
                             for name, f in figures.items()
                             for k in f["errors"]]
    print("validation_report: %s (%d runs)"
          % (os.path.join(directory, "index.html"), len(names)))
    if failed:
        print("validation_report: error: the page lacks %s (see above)"
              % ", ".join(failed), file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
