#!/usr/bin/env python3
"""A TEST FIXTURE ONLY: builds a report directory of the form that
`shearzone validate` writes (report/report.json, report/profiles.csv and
the runs under runs/) from the existing DEM runs of the repository
(results/validation/refraction/runs, else results/dem-refraction/runs),
so that scripts/validation_report.py and tests/validation/check_page.py
can be run and tested without the C++ side.

Nothing here is a validation result, and its numbers are not those of
`shearzone validate`. The DEM numbers are the runs' own (summary.json,
fields.csv, spheres.csv); the rest has the right form and plausible
values only:
* a model ("quasi-static", "mu(I)") takes its angles, points and grid.csv
  from the solve beside the run (runs/NAME.MODEL/) where there is one;
  otherwise it is made up: the exact Snell path, slightly perturbed, with
  no grid (quasi-static) or a synthetic tanh grid (mu(I));
* the exact paths come from a dense search here, the expected frictions
  from the calibration's fits (results/calibration);
* the profiles are the velocity of fields.csv (DEM) and of the grids
  interpolated along the normals of the centre line, with an invented
  standard error for the DEM; the zone widths come from those profiles;
* the verdicts follow the rule of `shearzone validate` with its
  tolerances made up here;
* one run's name gets odd characters (space, parentheses, '|', '=') to
  exercise the renderer's safe file names; the same run is labelled
  friction mixing "geometric mean" and wall roughness "lattice", which it
  was NOT run with (every DEM run here has the defaults: minimum, random,
  first material), to exercise the page's set-up variants;
* the calibrated ratio curves (calibration.ratio_curves) and the errors of
  the expected ratios come from the calibration's fits and their
  covariances (mu_eff.csv), propagated to first order, the measured range
  from its I_min, I_max;
* the interface before the shear is the nominal one (the materials set by
  its side, no sphere misclassified); the interface after it is fitted
  here (a coarser search than `shearzone validate`'s), and the centre
  line's angles against it (oblique runs only) are those of the straight
  lines from A and B to the point where the DEM's centre line A - P - B
  crosses it, with the nominal angles' errors (not the blocks' own
  crossings);
* the comparisons pair each run with the run of the same frictions and
  angle at the reference set-up (R = 40, L = 20 r_min, I = 0.03, the
  default variants) where the fixture has one.

With --sparse the report loses optional pieces on purpose (a run
without its directory, widths or models, a run whose numbers are all null,
a model grid that does not exist, no calibration, no systems, no
profiles.csv), to check that the page renders them as absent.

With --sparse, the newer keys are also missing or null for some runs
(the DEM's and a model's sin-ratios, the measured interfaces, the
variants), the ratio curves are gone with the calibration, and one
comparison has only nulls and a run the report lacks.

usage: make_fixture.py OUTDIR [--all | --runs PREFIX ...] [--sparse]
  (default runs: A_alpha0; A_alpha30 and C_alpha30 at I = 0.03 and 0.01;
  B_alpha30 (L = 10 r_min); a prefix matches a run's whole name or up to
  an '_')
  then: python3 scripts/validation_report.py OUTDIR/report
        python3 tests/validation/check_page.py OUTDIR/report
"""
import argparse
import csv
import json
import math
import os
import platform
import re
import shutil
import socket
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, os.pardir, os.pardir))
# where the existing DEM runs lie (the validation campaign's, else the
# earlier sweep's)
RUN_PLACES = [os.path.join(ROOT, "results", "validation", "refraction",
                           "runs"),
              os.path.join(ROOT, "results", "dem-refraction", "runs")]
CALIBRATION = os.path.join(ROOT, "results", "calibration")
DEFAULT_RUNS = ["A_alpha0_R40_L20_I0.03", "A_alpha30_R40_L20_I0.03",
                "A_alpha30_R40_L20_I0.01", "B_alpha30_R40_L10_I0.03",
                "C_alpha30_R40_L20_I0.03", "C_alpha30_R40_L20_I0.01"]
# the runs the fixture can use: R = 40 r_min, any length, I = 0.0..., no
# sampling or mixing suffix
RUN_PATTERN = r"[ABC]_alpha\d+_R40(_L\d+)?_I0\.\d+"
# the reference set-up of the comparisons and the variants' defaults
REFERENCE = {"R_over_Rmin": 40, "length_over_Rmin": 20, "I_target": 0.03}
VARIANT_DEFAULTS = {"friction_mixing": "minimum", "wall_roughness": "random",
                    "preparation": "first material"}
# what the odd-named run is labelled with (it was not run so)
ODD_VARIANTS = {"friction_mixing": "geometric mean",
                "wall_roughness": "lattice"}
# the calibrated ratio curves' grid of I
RATIO_GRID = np.logspace(-4, -1, 49)
# the run whose report name gets odd characters
ODD_NAME_RUN = "C_alpha30_R40_L20_I0.01"
R_MIN = 5e-4          # m, as results/dem-refraction/run.py
STATIONS = [0.15, 0.35, 0.55]   # |s| / R of the profile stations per side


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def fl(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


# ---------------------------------------------------------------- the laws

def calibrated_laws():
    """mu -> mu_eff(I) of the calibration's adopted form (mu_eff.csv's
    mu_eff_form, parameters from fits.csv); I = 0 is quasi-static."""
    forms = {fl(r["mu"]): r["mu_eff_form"]
             for r in rows(os.path.join(CALIBRATION, "mu_eff.csv"))}
    laws = {}
    for r in rows(os.path.join(CALIBRATION, "fits.csv")):
        mu = fl(r["mu"])
        if forms.get(mu) != r["form"]:
            continue
        c0, c1, th = fl(r["c0"]), fl(r["c1"]), fl(r["theta"])
        if r["form"] == "mu(I)":
            laws[mu] = (lambda c0, c1, th: lambda i:
                        c0 + c1 * i / (th + i))(c0, c1, th)
        else:
            laws[mu] = (lambda c0, c1, th: lambda i:
                        c0 + c1 * i ** th)(c0, c1, th)
    return laws


def law_parameters():
    """mu -> (f(p, I), p, covariance of p, I_min, I_max) of the adopted
    form in mu_eff.csv: mu(I): p = (mu_s, mu_2, I_0), f = mu_s + (mu_2 -
    mu_s) I / (I_0 + I); power law: p = (mu_0, a, b), f = mu_0 + a I^b."""
    def mu_i(p, i):
        return p[0] + (p[1] - p[0]) * i / (p[2] + i)

    def power(p, i):
        return p[0] + p[1] * i ** p[2]

    out = {}
    for r in rows(os.path.join(CALIBRATION, "mu_eff.csv")):
        if r["mu_eff_form"] == "mu(I)":
            f, names, cov = mu_i, ("mu_s", "mu_2", "I_0"), "mu_i_cov_"
        else:
            f, names, cov = power, ("power_mu_0", "power_a", "power_b"), \
                "power_cov_"
        p = np.array([fl(r[n]) for n in names])
        c = np.zeros((3, 3))
        for a in range(3):
            for b in range(a, 3):
                c[a, b] = c[b, a] = fl(r["%s%d%d" % (cov, a, b)])
        out[fl(r["mu"])] = (f, p, c, fl(r["I_min"]), fl(r["I_max"]))
    return out


def law_with_error(law, i):
    """mu_eff(I) and its standard error (first order in the parameters)."""
    f, p, c, _, _ = law
    v = f(p, i)
    g = np.zeros(3)
    for k in range(3):
        h = 1e-6 * max(abs(p[k]), 1e-3)
        q = p.copy()
        q[k] += h
        g[k] = (f(q, i) - v) / h
    return float(v), float(math.sqrt(max(0.0, g @ c @ g)))


def ratio_with_error(params, mu1, mu2, i):
    """mu_eff(mu2, I) / mu_eff(mu1, I) and its standard error (the two
    materials' calibrations independent)."""
    a, ea = law_with_error(params[mu1], i)
    b, eb = law_with_error(params[mu2], i)
    r = b / a
    return r, abs(r) * math.hypot(ea / a, eb / b)


def ratio_curves(params, systems):
    """calibration.ratio_curves: one per pair of frictions."""
    pairs = {}
    for s in systems:
        pairs.setdefault((s["mu1"], s["mu2"]), []).append(s["name"])
    out = []
    for (mu1, mu2), names in pairs.items():
        if mu1 not in params or mu2 not in params:
            continue
        qs, qse = ratio_with_error(params, mu1, mu2, 0.0)
        pts = []
        for i in RATIO_GRID:
            r, e = ratio_with_error(params, mu1, mu2, float(i))
            pts.append({"I": float(i), "ratio": r, "err": e})
        out.append({"systems": names, "mu1": mu1, "mu2": mu2,
                    "quasi_static": qs, "quasi_static_err": qse,
                    "I_min": max(params[mu1][3], params[mu2][3]),
                    "I_max": min(params[mu1][4], params[mu2][4]),
                    "points": pts})
    return out


def calibration_section(laws, materials):
    table = rows(os.path.join(CALIBRATION, "mu_eff.csv"))
    curves = [{"I": 0.0, "label": "quasi-static",
               "points": [{"mu": fl(r["mu"]), "mu_eff": fl(r["mu_eff"]),
                           "err": fl(r["mu_eff_err"])} for r in table]}]
    for i in (0.01, 0.03):
        # the laws' errors are not propagated here: err null
        curves.append({"I": i, "label": "I = %g" % i,
                       "points": [{"mu": mu, "mu_eff": laws[mu](i),
                                   "err": None} for mu in sorted(laws)]})
    measured = [{"mu": fl(r["mu"]), "I": fl(r["I"]),
                 "mu_eff": fl(r["mu_eff"]), "err": fl(r["mu_eff_err"])}
                for r in rows(os.path.join(CALIBRATION, "points.csv"))]
    return {"table": "results/calibration/mu_eff.csv", "curves": curves,
            "measured": measured, "materials_used": sorted(materials)}


# ------------------------------------------------------- geometry, Snell

def frame(alpha_deg, offset):
    a = math.radians(alpha_deg)
    n = np.array([math.cos(a), -math.sin(a)])
    t = np.array([math.sin(a), math.cos(a)])
    return n, t, offset * n


def angles_at(p, n):
    """phi1, phi2 (deg) of the path A - p - B to the interface normal."""
    a, b = np.array([-1.0, 0.0]), np.array([1.0, 0.0])
    out = []
    for v in (p - a, b - p):
        c = abs(float(v @ n)) / max(1e-300, float(np.hypot(*v)))
        out.append(math.degrees(math.acos(min(1.0, c))))
    return out


def exact_path(alpha_deg, offset, mu1, mu2):
    """The crossing path of least mu1 |AP| + mu2 |PB| over the interface
    points P (dense search, then refined)."""
    n, t, o = frame(alpha_deg, offset)
    h = math.sqrt(max(0.0, 1.0 - offset ** 2))
    a, b = np.array([-1.0, 0.0]), np.array([1.0, 0.0])

    def cost(s):
        p = o + s * t
        return mu1 * np.hypot(*(p - a)) + mu2 * np.hypot(*(b - p))

    ss = np.linspace(-h, h, 4001)
    k = int(np.argmin([cost(s) for s in ss]))
    lo, hi = ss[max(0, k - 1)], ss[min(len(ss) - 1, k + 1)]
    for _ in range(60):
        m1, m2 = lo + (hi - lo) / 3, hi - (hi - lo) / 3
        if cost(m1) < cost(m2):
            hi = m2
        else:
            lo = m1
    p = o + 0.5 * (lo + hi) * t
    phi1, phi2 = angles_at(p, n)
    return {"vertices_over_R": [[-1.0, 0.0], [float(p[0]), float(p[1])],
                                [1.0, 0.0]],
            "phi1_deg": phi1, "phi2_deg": phi2}


def point_from_angles(alpha_deg, offset, phi1, phi2):
    """The interface point whose path A - P - B has the angles phi1, phi2
    (the better match of both)."""
    n, t, o = frame(alpha_deg, offset)
    h = math.sqrt(max(0.0, 1.0 - offset ** 2))
    best = None
    for s in np.linspace(-h, h, 4001):
        p = o + s * t
        a1, a2 = angles_at(p, n)
        d = abs(a1 - phi1) + abs(a2 - phi2)
        if best is None or d < best[0]:
            best = (d, p)
    return [float(best[1][0]), float(best[1][1])]


def fitted_interface(spheres, alpha_deg, offset):
    """The line (angle, offset) that separates the free spheres' materials
    best, searched near the nominal one."""
    free = spheres[spheres[:, 4] == 0]
    xy, mat = free[:, :2], free[:, 3]
    a = math.radians(alpha_deg)
    nominal = int(np.count_nonzero(
        (xy @ np.array([math.cos(a), -math.sin(a)]) > offset) != (mat == 1)))
    best = None
    for da in np.linspace(-3, 3, 25):
        a = math.radians(alpha_deg + da)
        d = xy @ np.array([math.cos(a), -math.sin(a)])
        for do in np.linspace(-0.05, 0.05, 21):
            wrong = np.count_nonzero((d > offset + do) != (mat == 1))
            if best is None or wrong < best[0]:
                best = (wrong, alpha_deg + da, offset + do)
    return best[1], best[2], best[0], nominal


# ---------------------------------------------------------------- fields

class Grid:
    """A regular grid CSV (rows j*nx+i, x fastest) with bilinear lookup."""

    def __init__(self, path):
        with open(path) as f:
            header = f.readline().strip().split(",")
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        self.xs = np.unique(data[:, header.index("x_over_R")])
        self.ys = np.unique(data[:, header.index("y_over_R")])
        shape = (len(self.ys), len(self.xs))
        self.col = {h: data[:, k].reshape(shape) for k, h in
                    enumerate(header)}

    def at(self, key, x, y):
        xs, ys, v = self.xs, self.ys, self.col[key]
        ok = self.col["valid"]
        i = np.searchsorted(xs, x) - 1
        j = np.searchsorted(ys, y) - 1
        if i < 0 or j < 0 or i + 1 >= len(xs) or j + 1 >= len(ys):
            return float("nan")
        if ok[j:j + 2, i:i + 2].min() < 1:
            return float("nan")
        fx = (x - xs[i]) / (xs[i + 1] - xs[i])
        fy = (y - ys[j]) / (ys[j + 1] - ys[j])
        return float((1 - fx) * (1 - fy) * v[j, i]
                     + fx * (1 - fy) * v[j, i + 1]
                     + (1 - fx) * fy * v[j + 1, i]
                     + fx * fy * v[j + 1, i + 1])


def station_frame(centre, s):
    """Point and unit normal (towards the upper wall) of the station at
    signed distance s from the crossing along the centre line A-C-B."""
    c = np.array(centre)
    end = np.array([1.0, 0.0]) if s > 0 else np.array([-1.0, 0.0])
    d = end - c
    d = d / np.hypot(*d)
    p = c + abs(s) * d
    nrm = np.array([-d[1], d[0]])
    if nrm[1] < 0:
        nrm = -nrm
    return p, nrm


def width_from_profile(ns, us):
    """Zone width (in d): twice the distance between the u = -0.25 and
    u = +0.25 crossings (the width of a linear profile of the same
    slope at the centre)."""
    ok = np.isfinite(us)
    ns, us = ns[ok], us[ok]
    if len(ns) < 4 or us.min() > -0.25 or us.max() < 0.25:
        return float("nan")
    order = np.argsort(us)
    lo = float(np.interp(-0.25, us[order], ns[order]))
    hi = float(np.interp(0.25, us[order], ns[order]))
    return 2.0 * abs(hi - lo)


# ------------------------------------------------------------------ main

def sin_ratio(p1, e1, p2, e2, alpha=None):
    """sin p1 / sin p2 with its error; null at alpha = 0 (0/0)."""
    s1, s2 = math.sin(math.radians(p1)), math.sin(math.radians(p2))
    if alpha == 0 or abs(s2) < 1e-9 or abs(s1) < 1e-9:
        return None, None
    r = s1 / s2
    e = abs(r) * math.hypot(math.radians(e1) / math.tan(math.radians(p1)),
                            math.radians(e2) / math.tan(math.radians(p2)))
    return r, e


def verdict(quantity, dem, dem_err, model, value, tol, value_err=None):
    """A verdict by the rule of `shearzone validate` (model - DEM in the
    combined standard errors, else in percent of |DEM|; no value: fail)."""
    def ok(x):
        return x is not None and math.isfinite(x)
    has_error = ok(dem_err) and dem_err > 0
    v = {"quantity": quantity, "dem": dem,
         "dem_err": dem_err if has_error else None, "model": model,
         "value": value, "value_err": value_err,
         "difference_sigmas": None, "difference_percent": None,
         "pass": False}
    if not (ok(dem) and ok(value)):
        return v
    diff = value - dem
    if has_error:
        v["difference_sigmas"] = diff / math.hypot(
            dem_err, value_err if ok(value_err) else 0.0)
    if dem != 0:
        v["difference_percent"] = 100.0 * diff / abs(dem)
    if v["difference_sigmas"] is not None:
        v["pass"] = abs(v["difference_sigmas"]) <= tol["sigmas"]
    elif v["difference_percent"] is not None:
        v["pass"] = abs(v["difference_percent"]) <= tol["percent"]
    return v


def safe(name):
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("._") or "run"


def synthetic_grid(path, vertices, alpha, offset, w):
    """A grid.csv with a tanh velocity step of half-width w (in R) about the
    path `vertices` (signed distance > 0 above it)."""
    v = np.array(vertices)
    nn = 121
    g = np.linspace(-1, 1, nn)
    gx, gy = np.meshgrid(g, g)
    dist = np.full(gx.shape, np.inf)
    sign = np.ones(gx.shape)
    for k in range(len(v) - 1):
        a, b = v[k], v[k + 1]
        ab = b - a
        tt = np.clip(((gx - a[0]) * ab[0] + (gy - a[1]) * ab[1]) / (ab @ ab),
                     0, 1)
        px, py = a[0] + tt * ab[0], a[1] + tt * ab[1]
        dd = np.hypot(gx - px, gy - py)
        closer = dd < dist
        dist = np.where(closer, dd, dist)
        cross = ab[0] * (gy - a[1]) - ab[1] * (gx - a[0])
        sign = np.where(closer, np.sign(cross) + (cross == 0), sign)
    sd = sign * dist
    u = 0.5 * np.tanh(sd / w)
    rate = 0.5 / w / np.cosh(sd / w) ** 2
    n, _, _ = frame(alpha, offset)
    mat = np.where(gx * n[0] + gy * n[1] < offset, 1, 2)
    valid = (gx ** 2 + gy ** 2 <= 1.0).astype(int)
    with open(path, "w") as f:
        f.write("x_over_R,y_over_R,u_over_V,shear_rate_R_over_V,"
                "material,valid\n")
        for j in range(nn):
            for i in range(nn):
                f.write("%.6g,%.6g,%.6g,%.6g,%d,%d\n"
                        % (gx[j, i], gy[j, i], u[j, i], rate[j, i],
                           mat[j, i], valid[j, i]))


def point(p, scale):
    return [p[0] / scale, p[1] / scale] if p else None


def centre_crossing(centre, alpha_deg, offset):
    """Where the centre line A - P - B (P = centre) crosses the line
    x cos a - y sin a = offset, or None."""
    n, _, _ = frame(alpha_deg, offset)
    pts = [np.array([-1.0, 0.0]), np.array(centre, dtype=float),
           np.array([1.0, 0.0])]
    for a, b in zip(pts, pts[1:]):
        da, db = float(a @ n) - offset, float(b @ n) - offset
        if da == db or da * db > 0:
            continue
        return a + (b - a) * (da / (da - db))
    return None


def drift_of(src):
    """The centre-line ratio's drift across the window from the blocks of
    angles.csv (rows after the window and its halves), by the rule of
    `shearzone validate`; None without 3 finite blocks."""
    path = os.path.join(src, "angles.csv")
    if not os.path.isfile(path):
        return None
    with open(path) as f:
        rows = [r for r in csv.DictReader(f)
                if r["window"].startswith("block")]
    q = []
    for r in rows:
        try:
            q.append(math.sin(math.radians(float(r["centre_phi1_deg"]))) /
                     math.sin(math.radians(float(r["centre_phi2_deg"]))))
        except (ValueError, ZeroDivisionError):
            return None
    n = len(q)
    if n < 3 or not all(math.isfinite(v) for v in q):
        return None
    mx, my = 0.5 * (n - 1), sum(q) / n
    sxx = sum((k - mx) ** 2 for k in range(n))
    slope = sum((k - mx) * (v - my) for k, v in enumerate(q)) / sxx
    rss = sum((v - my - slope * (k - mx)) ** 2 for k, v in enumerate(q))
    err = math.sqrt(rss / (n - 2) / sxx) * (n - 1)
    change = slope * (n - 1)
    return {"blocks": n, "block_ratios": q, "change": change,
            "change_err": err,
            "change_sigmas": change / err if err > 0 else None}


def build_run(src, out, laws, params, tol, rng, profile_rows):
    dirname = os.path.basename(src)
    summary = json.load(open(os.path.join(src, "summary.json")))
    system = dirname.split("_")[0]
    mu1, mu2 = summary["frictions"]
    alpha = summary["interface_angle_deg"]
    offset = summary["interface_offset_over_R"]
    name = dirname if "_L" in dirname else dirname.replace("_R40_",
                                                           "_R40_L20_")
    if name.startswith(ODD_NAME_RUN):
        name += " (mu=0.1|0.5)"
    target = os.path.join(out, "runs", safe(name))
    os.makedirs(target, exist_ok=True)
    for f in ("summary.json", "fields.csv", "spheres.csv"):
        shutil.copyfile(os.path.join(src, f), os.path.join(target, f))
    i_zone = summary["I_zone"]
    r_qs = laws[mu2](0.0) / laws[mu1](0.0)
    expected = [laws[mu](summary["zone_inertial%d" % k])
                for k, mu in ((1, mu1), (2, mu2))]

    qs = exact_path(alpha, offset, laws[mu1](0.0), laws[mu2](0.0))
    at_i = exact_path(alpha, offset, laws[mu1](i_zone), laws[mu2](i_zone))
    refraction = summary.get("refraction_point_over_R") or point_from_angles(
        alpha, offset, summary["phi1_deg"], summary["phi2_deg"])
    centre = summary.get("centre_line_point_over_R") or point_from_angles(
        alpha, offset, summary["centre_line_phi1_deg"],
        summary["centre_line_phi2_deg"])
    spheres = np.loadtxt(os.path.join(src, "spheres.csv"), delimiter=",",
                         skiprows=1, ndmin=2)
    fit_alpha, fit_offset, misclassified, misclassified_nominal = \
        fitted_interface(spheres, alpha, offset)
    r_i, r_i_err = ratio_with_error(params, mu1, mu2, i_zone)
    at_i_fit = exact_path(fit_alpha, fit_offset, laws[mu1](i_zone),
                          laws[mu2](i_zone))

    # R in metres; V / R times t_i: the factor from R/V to t_i units
    radius = summary["R_over_Rmin"] * R_MIN
    scale = summary["inertial_time"] * summary["wall_speed"] / radius
    d_over_r = summary["mean_diameter"] / radius

    # the models: the solves beside the run where they exist (their
    # summary.json and grid.csv), else made up: the exact path, slightly
    # perturbed, with no grid (quasi-static) or a tanh grid (mu(I))
    models, model_fields = {}, {}
    for model in ("quasi-static", "mu(I)"):
        msum = os.path.join(src + "." + model, "summary.json")
        gdir = os.path.join(out, "runs", safe(name) + "." + model)
        if os.path.exists(msum):
            ms = json.load(open(msum))
            length = (ms.get("scene") or {}).get("radius", 1.0)
            grid = None
            if os.path.exists(os.path.join(src + "." + model, "grid.csv")):
                os.makedirs(gdir, exist_ok=True)
                shutil.copyfile(os.path.join(src + "." + model, "grid.csv"),
                                os.path.join(gdir, "grid.csv"))
                grid = os.path.join(gdir, "grid.csv")
            models[model] = {
                "phi1_deg": ms.get("largest_shear_rate_phi1_deg",
                                   ms["phi1_deg"]),
                "phi2_deg": ms.get("largest_shear_rate_phi2_deg",
                                   ms["phi2_deg"]),
                "centre_phi1_deg": ms["centre_line_phi1_deg"],
                "centre_phi2_deg": ms["centre_line_phi2_deg"],
                "refraction_point_over_R": point(
                    ms.get("largest_shear_rate_point")
                    or ms.get("refraction_point"), length),
                "centre_point_over_R": point(ms.get("zero_crossing"),
                                             length),
                "grid": grid}
        else:
            path = qs if model == "quasi-static" else at_i
            # a made-up discretisation error (none at normal incidence,
            # where the angles vanish)
            j = rng.standard_normal(4) * (0.3 if alpha else 0.0)
            grid = None
            if model == "mu(I)":
                os.makedirs(gdir, exist_ok=True)
                grid = os.path.join(gdir, "grid.csv")
                synthetic_grid(grid, path["vertices_over_R"], alpha, offset,
                               4.0 * d_over_r)
            models[model] = {
                "phi1_deg": path["phi1_deg"] + j[0],
                "phi2_deg": path["phi2_deg"] + j[1],
                "centre_phi1_deg": path["phi1_deg"] + j[2],
                "centre_phi2_deg": path["phi2_deg"] + j[3],
                "refraction_point_over_R": path["vertices_over_R"][1],
                "centre_point_over_R": path["vertices_over_R"][1],
                "grid": grid}
        m = models[model]
        m["velocity_rms_over_V"] = None
        m["shear_rate_scale_ti"] = scale if m["grid"] else None
        if m["grid"]:
            model_fields[model] = Grid(m["grid"])
            m["grid"] = os.path.relpath(m["grid"],
                                        os.path.join(out, "report"))

    # profiles and widths at the stations of the DEM's centre line; the
    # station numbers run over both materials, as `shearzone validate`
    # writes them
    fields = Grid(os.path.join(src, "fields.csv"))
    ns = np.arange(-15.0, 15.01, 0.5)
    widths = {src_: {"material1": [], "material2": []}
              for src_ in ["DEM"] + list(models)}
    squares = {model: [] for model in models}
    station = 0
    for material, sign_s in ((1, -1), (2, 1)):
        for k, s in enumerate(STATIONS):
            s_signed = sign_s * s
            p, nrm = station_frame(centre, s_signed)
            us = np.array([fields.at("u_over_V", *(p + x * d_over_r * nrm))
                           for x in ns])
            err = 0.01 + 0.03 * (1 - 4 * us ** 2).clip(0)
            known_err = not (material == 2 and k == 2)
            for x, uu, ee in zip(ns, us, err):
                if math.isfinite(uu):
                    profile_rows.append(
                        [name, "DEM", material, station, s_signed, x, uu,
                         ee if known_err else ""])
            wd = width_from_profile(ns, us)
            widths["DEM"]["material%d" % material].append(
                {"s_over_R": s_signed,
                 "width": wd if math.isfinite(wd) else None,
                 "err": 0.05 * wd if known_err and math.isfinite(wd)
                 else None})
            for model in models:
                if model in model_fields:
                    um = np.array([model_fields[model].at(
                        "u_over_V", *(p + x * d_over_r * nrm)) for x in ns])
                else:
                    mw = 1.2 * (1 + 0.15 * rng.standard_normal())
                    um = 0.5 * np.tanh(ns / (mw / 2))
                for x, uu in zip(ns, um):
                    if math.isfinite(uu):
                        profile_rows.append([name, model, material, station,
                                             s_signed, x, uu, ""])
                ok = np.isfinite(um) & np.isfinite(us)
                squares[model] += list((um[ok] - us[ok]) ** 2)
                wm = width_from_profile(ns, um)
                widths[model]["material%d" % material].append(
                    {"s_over_R": s_signed,
                     "width": wm if math.isfinite(wm) else None,
                     "err": None})
            station += 1
    for model, m in models.items():
        m["zone_width_over_d"] = widths[model]
        if squares[model]:
            m["velocity_rms_over_V"] = math.sqrt(np.mean(squares[model]))

    def ratio(p1, p2):
        return sin_ratio(p1, 0.0, p2, 0.0, alpha)[0]

    e1, e2 = summary["phi1_deg_err"], summary["phi2_deg_err"]
    c1, c2 = (summary["centre_line_phi1_deg_err"],
              summary["centre_line_phi2_deg_err"])
    r_dem, r_dem_err = sin_ratio(summary["phi1_deg"], e1,
                                 summary["phi2_deg"], e2, alpha)
    rc_dem, rc_dem_err = sin_ratio(summary["centre_line_phi1_deg"], c1,
                                   summary["centre_line_phi2_deg"], c2, alpha)
    for m in models.values():
        m["centre_sin_ratio"] = ratio(m["centre_phi1_deg"],
                                      m["centre_phi2_deg"])
        m["largest_sin_ratio"] = ratio(m["phi1_deg"], m["phi2_deg"])

    def vs_expected(r, e):
        """(sigmas, percent) of r - the calibrated ratio at I_zone."""
        if r is None:
            return None, None
        return ((r - r_i) / math.hypot(e, r_i_err),
                100.0 * (r - r_i) / abs(r_i))

    # the centre line against the fitted interface (as `shearzone
    # validate`: only for oblique runs whose centre line crosses it)
    measured = None
    q = centre_crossing(centre, fit_alpha, fit_offset) if alpha else None
    if q is not None:
        m1, m2 = angles_at(q, frame(fit_alpha, fit_offset)[0])
        rm, rm_err = sin_ratio(m1, c1, m2, c2, alpha)
        measured = {
            "alpha_deg": fit_alpha, "offset_over_R": fit_offset,
            "centre_point_over_R": [float(q[0]), float(q[1])],
            "centre_phi1_deg": m1, "centre_phi1_err": c1,
            "centre_phi2_deg": m2, "centre_phi2_err": c2,
            "centre_sin_ratio": rm, "centre_sin_ratio_err": rm_err,
            "centre_errors_from": "the centre line's angles on the nominal "
                                  "interface",
            "centre_sin_ratio_vs_expected_sigmas": vs_expected(rm,
                                                               rm_err)[0],
            "exact_phi1_deg": at_i_fit["phi1_deg"],
            "exact_phi2_deg": at_i_fit["phi2_deg"]}
    sig, pct = vs_expected(rc_dem, rc_dem_err)

    verdicts = []
    for model, m in models.items():
        verdicts.append(verdict("centre-line sin-ratio", rc_dem, rc_dem_err,
                                model, ratio(m["centre_phi1_deg"],
                                             m["centre_phi2_deg"]), tol))
        verdicts.append(verdict("sin-ratio (largest shear rate)", r_dem,
                                r_dem_err, model,
                                ratio(m["phi1_deg"], m["phi2_deg"]), tol))
        verdicts.append(verdict("centre-line phi1",
                                summary["centre_line_phi1_deg"], c1, model,
                                m["centre_phi1_deg"], tol))
        verdicts.append(verdict("centre-line phi2",
                                summary["centre_line_phi2_deg"], c2, model,
                                m["centre_phi2_deg"], tol))
    for k in (1, 2):
        verdicts.append(verdict(
            "zone friction %d" % k, summary["zone_friction%d" % k],
            summary["zone_friction%d_err" % k], "calibrated law",
            expected[k - 1], tol, value_err=0.0015))

    variants = dict(VARIANT_DEFAULTS)
    if name.startswith(ODD_NAME_RUN):
        variants.update(ODD_VARIANTS)
    i_target = float(re.search(r"_I([0-9.]+)", dirname).group(1))
    return {
        "name": name, "system": system, "mu1": mu1, "mu2": mu2,
        "alpha_deg": alpha, "offset_over_R": offset,
        "R_over_Rmin": summary["R_over_Rmin"],
        "length_over_Rmin": summary["length_over_Rmin"],
        "particles": summary["spheres"], "engine": "native",
        "I_target": i_target, "I_zone": i_zone,
        "phi1_deg": summary["phi1_deg"], "phi1_err": e1,
        "phi2_deg": summary["phi2_deg"], "phi2_err": e2,
        "centre_phi1_deg": summary["centre_line_phi1_deg"],
        "centre_phi1_err": c1,
        "centre_phi2_deg": summary["centre_line_phi2_deg"],
        "centre_phi2_err": c2,
        "ratio_expected_at_I": r_i, "ratio_expected_at_I_err": r_i_err,
        "ratio_expected_quasi_static": r_qs,
        "largest_sin_ratio": r_dem, "largest_sin_ratio_err": r_dem_err,
        "centre_sin_ratio": rc_dem, "centre_sin_ratio_err": rc_dem_err,
        "centre_sin_ratio_vs_expected_sigmas": sig,
        "centre_sin_ratio_vs_expected_percent": pct,
        "centre_sin_ratio_drift": drift_of(src),
        "friction_mixing": variants["friction_mixing"],
        "wall_roughness": variants["wall_roughness"],
        "preparation": variants["preparation"],
        # the campaign's group (`Runs 1` is the reference set-up)
        "group": 1 if variants == VARIANT_DEFAULTS and
        re.search(r"_R40_L20_I0\.03$", dirname) else 2,
        "zone_width_over_d": widths["DEM"],
        "directory": "../runs/" + safe(name),
        "revision": summary["revision"],
        "wall_seconds": summary["wall_seconds"], "steps": summary["steps"],
        "steady": summary["halves"]["steady"],
        "wall_speed": summary["wall_speed"],
        "mean_diameter": summary["mean_diameter"], "pressure": 100.0,
        "refraction_point_over_R": refraction, "centre_point_over_R": centre,
        "interface_alpha_deg": fit_alpha,
        "interface_offset_over_R": fit_offset,
        "interface_misclassified": misclassified,
        "interface_misclassified_nominal": misclassified_nominal,
        "interface_measured": measured,
        "interface_before_shear": {
            "alpha_deg": alpha, "offset_over_R": offset, "misclassified": 0,
            "misclassified_nominal": 0,
            "source": "the nominal interface: the materials were set by its "
                      "side when the shear started"},
        "exact_path": {"quasi-static": qs, "at_I_zone": at_i,
                       "at_I_zone_measured_interface": at_i_fit},
        "zone_friction1": summary["zone_friction1"],
        "zone_friction1_err": summary["zone_friction1_err"],
        "friction1_expected_at_zone_I": expected[0],
        "zone_friction2": summary["zone_friction2"],
        "zone_friction2_err": summary["zone_friction2_err"],
        "friction2_expected_at_zone_I": expected[1],
        "models": models, "verdicts": verdicts}


def nominal(run):
    """The campaign's R, L (in r_min) and I of a run, from its name (the
    report's R_over_Rmin is the radius measured after the compression)."""
    m = re.search(r"_R(\d+)_L(\d+)_I([0-9.]+)", run["name"])
    if not m:
        return {"R_over_Rmin": None, "length_over_Rmin": None,
                "I_target": None}
    return {"R_over_Rmin": float(m.group(1)),
            "length_over_Rmin": float(m.group(2)),
            "I_target": float(m.group(3))}


def set_up(run):
    """What a comparison tells apart: (label, value, unit) per key."""
    n = nominal(run)
    return [("inertial number", n["I_target"], ""),
            ("length", n["length_over_Rmin"], " r_min"),
            ("radius", n["R_over_Rmin"], " r_min"),
            ("friction mixing", run.get("friction_mixing"), ""),
            ("wall roughness", run.get("wall_roughness"), ""),
            ("preparation", run.get("preparation"), "")]


def is_reference(run):
    n = nominal(run)
    return all(n[k] == v for k, v in REFERENCE.items()) and all(
        run.get(k) == v for k, v in VARIANT_DEFAULTS.items())


def comparisons(runs):
    """Each run not at the reference set-up against the reference run of
    the same frictions and angle (the centre-line ratios)."""
    def text(v):
        if v is None:
            return "?"
        return "%g" % v if isinstance(v, (int, float)) else str(v)

    out = []
    refs = [r for r in runs if is_reference(r)]
    for run in runs:
        if is_reference(run):
            continue
        ref = next((r for r in refs if (r["mu1"], r["mu2"], r["alpha_deg"],
                                        r["offset_over_R"]) ==
                    (run["mu1"], run["mu2"], run["alpha_deg"],
                     run["offset_over_R"])), None)
        if ref is None:
            continue
        differs = ["%s %s against %s%s" % (label, text(a), text(b), unit)
                   for (label, a, unit), (_, b, _) in zip(set_up(run),
                                                          set_up(ref))
                   if a != b]
        c = {"run": run["name"], "reference": ref["name"],
             "differs_in": differs,
             "ratio": run.get("centre_sin_ratio"),
             "ratio_err": run.get("centre_sin_ratio_err"),
             "reference_ratio": ref.get("centre_sin_ratio"),
             "reference_ratio_err": ref.get("centre_sin_ratio_err"),
             "difference": None, "difference_err": None,
             "difference_sigmas": None, "difference_percent": None}
        if c["ratio"] is not None and c["reference_ratio"] is not None:
            d = c["ratio"] - c["reference_ratio"]
            de = math.hypot(c["ratio_err"] or 0.0,
                            c["reference_ratio_err"] or 0.0)
            c.update(difference=d, difference_err=de or None,
                     difference_sigmas=d / de if de else None,
                     difference_percent=100.0 * d / abs(
                         c["reference_ratio"]))
        out.append(c)
    return out


def find_runs(prefixes):
    """The DEM run directories whose names start with one of the prefixes
    (all of them for None), from the first place that has any."""
    for place in RUN_PLACES:
        if not os.path.isdir(place):
            continue
        dirs = sorted(os.path.join(place, d) for d in os.listdir(place)
                      if re.fullmatch(RUN_PATTERN, d)
                      and os.path.exists(os.path.join(place, d,
                                                      "summary.json")))
        if prefixes is not None:
            dirs = [d for d in dirs if any(
                os.path.basename(d) == p
                or os.path.basename(d).startswith(p + "_")
                for p in prefixes)]
        if dirs:
            return dirs
    return []


def sparsify(report):
    """Take optional pieces away (see --sparse)."""
    runs = report["runs"]
    report.pop("systems")
    report["calibration"] = {}
    report["machine"] = {"hostname": None}
    first = runs[0]
    first["directory"] = "../runs/does-not-exist"
    first["zone_width_over_d"] = None
    first["models"] = {}
    first["exact_path"] = {}
    if len(runs) > 1:
        # every number of the second run null, its angles NaN-like
        second = runs[1]
        for k, v in list(second.items()):
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                second[k] = None
        second["refraction_point_over_R"] = None
        second["exact_path"] = {"quasi-static": {"vertices_over_R": None,
                                                 "phi1_deg": None,
                                                 "phi2_deg": None}}
        for m in second["models"].values():
            m["grid"] = "../runs/no-such-grid/grid.csv"
            m["phi1_deg"] = None
            m["zone_width_over_d"] = {"material1": [], "material2": None}
        second["steady"] = None
    for v in report["verdicts"][::3]:
        v["dem_err"] = v["difference_sigmas"] = v["pass"] = None
    # the newer keys: absent for the first run, null for the second (above:
    # its numbers; here: its objects' numbers), the DEM's and a model's
    # ratios absent for the third (the page computes them from the angles)
    for key in ("interface_measured", "interface_before_shear",
                "centre_sin_ratio_drift",
                "friction_mixing", "wall_roughness", "preparation",
                "centre_sin_ratio_vs_expected_percent"):
        first.pop(key, None)
    if len(runs) > 1:
        second["interface_measured"] = {
            k: None for k in second.get("interface_measured") or {}}
        second["interface_before_shear"] = {
            k: None for k in second.get("interface_before_shear") or {}}
        second["friction_mixing"] = None
    if len(runs) > 2:
        third = runs[2]
        for key in ("centre_sin_ratio", "centre_sin_ratio_err",
                    "largest_sin_ratio", "largest_sin_ratio_err",
                    "centre_sin_ratio_vs_expected_sigmas",
                    "centre_sin_ratio_vs_expected_percent"):
            third.pop(key, None)
        third["interface_measured"] = None
        for m in list(third["models"].values())[:1]:
            m.pop("centre_sin_ratio", None)
            m.pop("largest_sin_ratio", None)
    report["comparisons"] = comparisons(runs) + [
        {"run": "no-such-run", "reference": None, "differs_in": None,
         "ratio": None, "ratio_err": None, "reference_ratio": None,
         "reference_ratio_err": None, "difference": None,
         "difference_err": None, "difference_sigmas": None,
         "difference_percent": None}]


def os_name():
    try:
        with open("/etc/os-release") as f:
            for line in f:
                if line.startswith("PRETTY_NAME="):
                    return line.split("=", 1)[1].strip().strip('"')
    except OSError:
        pass
    return platform.platform()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("outdir")
    ap.add_argument("--runs", nargs="+", default=None, metavar="PREFIX",
                    help="runs by name prefix, e.g. A_alpha30 (default: "
                    + ", ".join(DEFAULT_RUNS) + ")")
    ap.add_argument("--all", action="store_true",
                    help="every run that fits (R = 40 r_min, no sampling or "
                    "mixing suffix)")
    ap.add_argument("--sparse", action="store_true",
                    help="leave optional pieces out (see above)")
    a = ap.parse_args()
    dirs = find_runs(None if a.all else (a.runs or DEFAULT_RUNS))
    if not dirs:
        print("make_fixture: no DEM runs found in " + " or ".join(RUN_PLACES),
              file=sys.stderr)
        return 1
    report_dir = os.path.join(a.outdir, "report")
    os.makedirs(report_dir, exist_ok=True)

    laws = calibrated_laws()
    params = law_parameters()
    tol = {"sigmas": 3.0, "percent": 10.0}
    rng = np.random.default_rng(1)
    profile_rows = []
    runs = [build_run(d, a.outdir, laws, params, tol, rng, profile_rows)
            for d in dirs]
    systems = []
    for r in runs:
        if r["system"] not in [s["name"] for s in systems]:
            systems.append({"name": r["system"], "mu1": r["mu1"],
                            "mu2": r["mu2"]})
    materials = {m for r in runs for m in (r["mu1"], r["mu2"])}
    parameters = "\n".join([
        "# FIXTURE: not a real campaign file "
        "(tests/validation/make_fixture.py)",
        "subsection Campaign",
        "  set Name = refraction",
        "  set Systems = " + "; ".join("%s: %g, %g" % (s["name"], s["mu1"],
                                                       s["mu2"])
                                        for s in systems),
        "  set Interface angles = " + ", ".join(
            "%g" % x for x in sorted({r["alpha_deg"] for r in runs})),
        "  set Radius = 40",
        "  set Length = " + ", ".join(
            "%g" % x for x in sorted({r["length_over_Rmin"] for r in runs})),
        "  set Inertial numbers = " + ", ".join(
            "%g" % x for x in sorted({r["I_target"] for r in runs})),
        "  set Models = quasi-static, mu(I)",
        "  set Calibration table = results/calibration/mu_eff.csv",
        "end",
        "subsection Tolerances",
        "  set Sigmas = 3",
        "  set Percent = 10",
        "end", ""])
    report = {
        "revision": "fixture000000",
        "campaign": {"name": "refraction (fixture)",
                     "file": "results/validation/refraction.prm",
                     "parameters": parameters},
        "machine": {"hostname": socket.gethostname(),
                    "cpus": os.cpu_count(), "os": os_name(),
                    "shearzone": "fixture000000"},
        "calibration": dict(calibration_section(laws, materials),
                            ratio_curves=ratio_curves(params, systems)),
        "tolerances": tol,
        "systems": systems,
        "runs": runs,
        "comparisons": comparisons(runs),
        "verdicts": [dict(v, run=r["name"]) for r in runs
                     for v in r["verdicts"]],
    }

    if a.sparse:
        sparsify(report)

    def clean(x):
        # NaN is not JSON: null, as the C++ side writes it
        if isinstance(x, float) and not math.isfinite(x):
            return None
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, list):
            return [clean(v) for v in x]
        if isinstance(x, np.generic):
            return clean(x.item())
        return x

    with open(os.path.join(report_dir, "report.json"), "w") as f:
        json.dump(clean(report), f, indent=1, allow_nan=False)
    profiles = os.path.join(report_dir, "profiles.csv")
    if a.sparse:
        if os.path.exists(profiles):
            os.remove(profiles)
        print("fixture: --sparse: no profiles.csv")
    else:
        write_profiles(profiles, profile_rows)
    print("fixture: %s (%d runs)" % (report_dir, len(runs)))


def write_profiles(path, profile_rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["run", "source", "material", "station", "s_over_R",
                    "n_over_d", "u_over_V", "u_err"])
        for r in profile_rows:
            w.writerow([r[0], r[1], r[2], r[3], "%.6g" % r[4], "%.6g" % r[5],
                        "%.6g" % r[6], r[7] if r[7] == "" else "%.4g" % r[7]])


if __name__ == "__main__":
    sys.exit(main())
