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
  exercise the renderer's safe file names.

With --sparse the report loses optional pieces on purpose (a run
without its directory, widths or models, a run whose numbers are all null,
a model grid that does not exist, no calibration, no systems, no
profiles.csv), to check that the page renders them as absent.

usage: make_fixture.py OUTDIR [--all | --runs PREFIX ...] [--sparse]
  (default runs: A_alpha0, A_alpha30 and C_alpha30)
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
DEFAULT_RUNS = ["A_alpha0", "A_alpha30", "C_alpha30"]
# the run whose report name gets odd characters
ODD_NAME_RUN = "C_alpha30"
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
    best = None
    for da in np.linspace(-3, 3, 25):
        a = math.radians(alpha_deg + da)
        d = xy @ np.array([math.cos(a), -math.sin(a)])
        for do in np.linspace(-0.05, 0.05, 21):
            wrong = np.count_nonzero((d > offset + do) != (mat == 1))
            if best is None or wrong < best[0]:
                best = (wrong, alpha_deg + da, offset + do)
    return best[1], best[2]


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


def build_run(src, out, laws, tol, rng, profile_rows):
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
    r_i = laws[mu2](i_zone) / laws[mu1](i_zone)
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
    fit_alpha, fit_offset = fitted_interface(spheres, alpha, offset)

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

    return {
        "name": name, "system": system, "mu1": mu1, "mu2": mu2,
        "alpha_deg": alpha, "offset_over_R": offset,
        "R_over_Rmin": summary["R_over_Rmin"],
        "length_over_Rmin": summary["length_over_Rmin"],
        "particles": summary["spheres"], "engine": "native",
        "I_target": 0.03, "I_zone": i_zone,
        "phi1_deg": summary["phi1_deg"], "phi1_err": e1,
        "phi2_deg": summary["phi2_deg"], "phi2_err": e2,
        "centre_phi1_deg": summary["centre_line_phi1_deg"],
        "centre_phi1_err": c1,
        "centre_phi2_deg": summary["centre_line_phi2_deg"],
        "centre_phi2_err": c2,
        "ratio_expected_at_I": r_i, "ratio_expected_quasi_static": r_qs,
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
        "exact_path": {"quasi-static": qs, "at_I_zone": at_i},
        "zone_friction1": summary["zone_friction1"],
        "zone_friction1_err": summary["zone_friction1_err"],
        "friction1_expected_at_zone_I": expected[0],
        "zone_friction2": summary["zone_friction2"],
        "zone_friction2_err": summary["zone_friction2_err"],
        "friction2_expected_at_zone_I": expected[1],
        "models": models, "verdicts": verdicts}


def find_runs(prefixes):
    """The DEM run directories whose names start with one of the prefixes
    (all of them for None), from the first place that has any."""
    for place in RUN_PLACES:
        if not os.path.isdir(place):
            continue
        dirs = sorted(os.path.join(place, d) for d in os.listdir(place)
                      if re.fullmatch(r"[AC]_alpha\d+_R40(_L20)?_I0\.03", d)
                      and os.path.exists(os.path.join(place, d,
                                                      "summary.json")))
        if prefixes is not None:
            dirs = [d for d in dirs if any(
                os.path.basename(d).startswith(p + "_") for p in prefixes)]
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
                    help="all ten runs (A and C, alpha 0 to 60)")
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
    tol = {"sigmas": 3.0, "percent": 10.0}
    rng = np.random.default_rng(1)
    profile_rows = []
    runs = [build_run(d, a.outdir, laws, tol, rng, profile_rows)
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
        "  set Length = 20",
        "  set Inertial number = 0.03",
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
        "calibration": calibration_section(laws, materials),
        "tolerances": tol,
        "systems": systems,
        "runs": runs,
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
