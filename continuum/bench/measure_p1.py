#!/usr/bin/python3
"""Measure a P1 solution of the antiplane split-cylinder problem.

Usage:
    /usr/bin/python3 measure_p1.py DIR EXACT.json [--out FILE]

Reads DIR/solution.txt (the peer contract, see README.md) and DIR/peer.json
(scene parameters and solver metadata), and the exact reference EXACT.json
(the "exact" object of shearzone's summary.json; a file holding a whole
summary.json with an "exact" key is accepted too).  Writes DIR/summary.json
(or FILE) with the keys of shearzone's summary.json:

  zone_crosses_interface, phi1_deg, phi2_deg, refraction_point, sin_ratio,
  zero_crossing, max_shear_rate, dissipation, vertices, cells,
  errors {phi1_deg, phi2_deg, refraction_point_over_R, zero_crossing_over_R,
          u_l1, dissipation_relative}, exact, peer.

The measurement follows shearzone's (continuum/source/zone.cc):
  * shear rate on the interface: for each interface edge (an edge shared by
    a material-1 and a material-2 triangle) the mean of the two triangles'
    |grad u|, sampled at the edge midpoint; the refraction point is the
    vertex of the parabola through the largest sample and its two
    neighbours in the coordinate s along the interface;
  * phi1, phi2: angles between the interface normal and the straight lines
    from the refraction point to A = (-R, 0) and to B = (R, 0);
  * zero crossing: the first sign change of u along the interface vertices
    (u linear on each edge); without one the zone does not cross the
    interface and the angles are null;
  * dissipation: sum over triangles of p mu |grad u| area (exact for P1);
  * u_l1: integral over the disk of |u - u_exact| / (V R), u_exact = +V/2
    above the exact polyline (on the side of the upper wall), -V/2 below;
    the integral of |linear| is exact on each triangle, and the triangles
    the path passes through are subdivided 64-fold, the cut sub-triangles
    16-fold, and those cut again 4-fold, so that the jump of u_exact is
    resolved to h/64.
"""
import json
import math
import os
import sys

import numpy as np


def read_solution(path):
    with open(path) as f:
        header = f.readline()
        if not header.startswith("# shearzone P1 solution 1"):
            raise ValueError(f"{path}: not a shearzone P1 solution (header {header!r})")
        tok = f.readline().split()
        if tok[0] != "vertices":
            raise ValueError(f"{path}: expected 'vertices N'")
        n = int(tok[1])
        xyu = np.loadtxt(f, max_rows=n, ndmin=2)
        tok = f.readline().split()
        if tok[0] != "triangles":
            raise ValueError(f"{path}: expected 'triangles M'")
        m = int(tok[1])
        tri = np.loadtxt(f, max_rows=m, dtype=np.int64, ndmin=2)
    if xyu.shape != (n, 3) or tri.shape != (m, 4):
        raise ValueError(f"{path}: truncated ({xyu.shape}, {tri.shape})")
    return xyu[:, :2].copy(), xyu[:, 2].copy(), tri[:, :3].copy(), tri[:, 3].copy()


class Scene:
    def __init__(self, alpha_deg, offset, R=1.0):
        a = math.radians(alpha_deg)
        self.R = R
        self.c = offset
        self.t = np.array([math.sin(a), math.cos(a)])
        self.n = np.array([math.cos(a), -math.sin(a)])
        self.A = np.array([-R, 0.0])
        self.B = np.array([R, 0.0])

    def s_of(self, x):
        return x @ self.t

    def point(self, s):
        return self.c * self.n + s * self.t

    def angle_to_normal(self, d):
        dn = abs(d @ self.n)
        dt = abs(d[0] * self.n[1] - d[1] * self.n[0])
        return math.atan2(dt, dn)

    def angles(self, p):
        return self.angle_to_normal(self.A - p), self.angle_to_normal(self.B - p)


# ---------------------------------------------------------------- geometry

def gradients(xy, tri, u):
    """Per-triangle gradient of the P1 field and signed area."""
    p0, p1, p2 = xy[tri[:, 0]], xy[tri[:, 1]], xy[tri[:, 2]]
    e1, e2 = p1 - p0, p2 - p0
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    du1 = u[tri[:, 1]] - u[tri[:, 0]]
    du2 = u[tri[:, 2]] - u[tri[:, 0]]
    gx = (du1 * e2[:, 1] - du2 * e1[:, 1]) / det
    gy = (-du1 * e2[:, 0] + du2 * e1[:, 0]) / det
    return np.stack([gx, gy], axis=1), 0.5 * det


def interface_edges(tri, mat):
    """Edges shared by triangles of different materials: (m, 2) vertex pairs
    and the two triangles of each."""
    m = len(tri)
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    owner = np.tile(np.arange(m), 3)
    e.sort(axis=1)
    key = e[:, 0] * (tri.max() + 1) + e[:, 1]
    order = np.argsort(key, kind="stable")
    ks = key[order]
    dup = np.nonzero(ks[1:] == ks[:-1])[0]
    t0, t1 = owner[order[dup]], owner[order[dup + 1]]
    cross = mat[t0] != mat[t1]
    return e[order[dup[cross]]], t0[cross], t1[cross]


def int_pos_part(a, b, c):
    """Integral of max(f, 0) over a triangle, divided by its area, for the
    linear f with vertex values a, b, c (vectorised)."""
    v = np.sort(np.stack([a, b, c], axis=-1), axis=-1)
    lo, mid, hi = v[..., 0], v[..., 1], v[..., 2]
    out = np.zeros_like(lo)
    allpos = lo >= 0
    out[allpos] = (lo[allpos] + mid[allpos] + hi[allpos]) / 3
    # one positive vertex: a corner triangle
    one = (hi > 0) & (mid <= 0)
    h, m_, l = hi[one], mid[one], lo[one]
    out[one] = h ** 3 / (3 * (h - m_) * (h - l))
    # two positive vertices: f+ = f + f-, f- has one positive vertex (-lo)
    two = (mid > 0) & (lo < 0)
    h, m_, l = hi[two], mid[two], lo[two]
    neg = (-l) ** 3 / (3 * (m_ - l) * (h - l))
    out[two] = (h + m_ + l) / 3 + neg
    return out


def int_abs(a, b, c):
    """Integral of |f| / area for linear f with vertex values a, b, c."""
    return int_pos_part(a, b, c) + int_pos_part(-a, -b, -c)


def above_path(p, path):
    """True where the point is on the upper-wall side of the polyline path
    from A to B: the vertical ray upwards from the point crosses the path an
    even number of times before it leaves the disk through the upper wall."""
    x, y = p[..., 0], p[..., 1]
    count = np.zeros(x.shape, dtype=np.int64)
    for (x0, y0), (x1, y1) in zip(path[:-1], path[1:]):
        if x0 == x1:
            continue
        spans = ((x0 <= x) & (x < x1)) | ((x1 <= x) & (x < x0))
        yc = y0 + (y1 - y0) * (x - x0) / (x1 - x0)
        count += spans & (yc > y)
    return count % 2 == 0


def distance_to_path(p, path):
    d = np.full(p.shape[:-1], np.inf)
    for a, b in zip(path[:-1], path[1:]):
        ab = b - a
        L2 = ab @ ab
        s = np.clip(((p - a) @ ab) / L2, 0.0, 1.0) if L2 > 0 else np.zeros(p.shape[:-1])
        q = a + s[..., None] * ab
        d = np.minimum(d, np.hypot(p[..., 0] - q[..., 0], p[..., 1] - q[..., 1]))
    return d


def subdivision(level):
    """Barycentric coordinates (k, 3, 3) of the 4**level sub-triangles of the
    uniform subdivision of the reference triangle."""
    n = 2 ** level
    subs = []
    for i in range(n):
        for j in range(n - i):
            subs.append([(i, j), (i + 1, j), (i, j + 1)])
            if i + j < n - 1:
                subs.append([(i + 1, j), (i + 1, j + 1), (i, j + 1)])
    ij = np.array(subs, dtype=float) / n          # (k, 3, 2)
    lam = np.concatenate([1 - ij.sum(-1, keepdims=True), ij], axis=-1)
    return lam                                    # (k, 3 vertices, 3 bary)


def l1_error(P, U, path, V, level_refinements=(3, 2, 1)):
    """Integral of |u - u_exact| over triangles P (m, 3, 2) with vertex values
    U (m, 3); u_exact = +-V/2 across path.  The triangles the path passes
    through (vertices on both sides, or a path vertex within reach) are
    subdivided, recursively; the others are integrated exactly."""
    m = len(P)
    side = above_path(P.reshape(-1, 2), path).reshape(m, 3)
    cut = side.any(axis=1) & ~side.all(axis=1)
    # A straight segment can only enter and leave a triangle through two
    # different edges; a path that does not separate the vertices can meet
    # the triangle only around one of its own vertices.
    cen = P.mean(axis=1)
    rad = np.max(np.hypot(*(P - cen[:, None, :]).transpose(2, 0, 1)), axis=1)
    for q in path:
        cut |= np.hypot(cen[:, 0] - q[0], cen[:, 1] - q[1]) <= rad * (1 + 1e-9)
    area = 0.5 * np.abs((P[:, 1, 0] - P[:, 0, 0]) * (P[:, 2, 1] - P[:, 0, 1])
                        - (P[:, 1, 1] - P[:, 0, 1]) * (P[:, 2, 0] - P[:, 0, 0]))
    whole = ~cut if level_refinements else np.ones(m, dtype=bool)
    ue = np.where(above_path(cen[whole], path), V / 2, -V / 2)
    total = np.sum(area[whole] * int_abs(*(U[whole] - ue[:, None]).T))
    if not level_refinements or not cut.any():
        return total
    lam = subdivision(level_refinements[0])     # (k, 3, 3)
    Pn, Un = P[cut], U[cut]
    Ps = np.matmul(lam[None], Pn[:, None]).reshape(-1, 3, 2)
    Us = (Un @ lam.reshape(-1, 3).T).reshape(-1, 3)
    return total + l1_error(Ps, Us, path, V, level_refinements[1:])


# ---------------------------------------------------------------- measure

def parabola_peak(s, r, k):
    s_peak = s[k]
    if 0 < k < len(s) - 1:
        x0, x1, x2 = s[k - 1], s[k], s[k + 1]
        y0, y1, y2 = r[k - 1], r[k], r[k + 1]
        if x1 > x0 and x2 > x1:
            d1 = (y1 - y0) / (x1 - x0)
            d2 = (y2 - y1) / (x2 - x1)
            curv = (d2 - d1) / (x2 - x0)
            if curv < 0:
                s_peak = min(max(0.5 * (x0 + x1) - d1 / (2 * curv), x0), x2)
    return s_peak


def measure(xy, u, tri, mat, params, exact):
    R = float(params.get("R", 1.0))
    V = float(params.get("V", 0.01))
    p = float(params.get("p", 1000.0))
    mu = {1: float(params["mu1"]), 2: float(params["mu2"])}
    sc = Scene(float(params["alpha"]), float(params["offset"]), R)

    # The interface must be a mesh line: no triangle may have vertices
    # strictly on both sides of it, and its material must be its side's.
    sd = xy @ sc.n - sc.c
    dA, dB = sc.A @ sc.n - sc.c, sc.B @ sc.n - sc.c
    side1 = -1.0 if (dA < 0 or (dA == 0 and dB > 0)) else 1.0
    d = sd[tri] * side1
    tol = 1e-9 * R
    bad = np.where(mat == 1, d.min(axis=1) < -tol, d.max(axis=1) > tol)
    if bad.any():
        raise ValueError(f"{int(bad.sum())} triangles straddle the interface or carry "
                         "the wrong material: the interface is not a mesh line")

    grad, sarea = gradients(xy, tri, u)
    if np.any(sarea == 0):
        raise ValueError("degenerate triangle in the mesh")
    area = np.abs(sarea)
    gnorm = np.hypot(grad[:, 0], grad[:, 1])
    mu_t = np.where(mat == 1, mu[1], mu[2])
    dissipation = float(p * np.sum(mu_t * gnorm * area))

    edges, t0, t1 = interface_edges(tri, mat)
    if len(edges) == 0:
        raise ValueError("no interface edges found (materials not set?)")
    mid = 0.5 * (xy[edges[:, 0]] + xy[edges[:, 1]])
    s_mid = sc.s_of(mid)
    rate = 0.5 * (gnorm[t0] + gnorm[t1])
    o = np.argsort(s_mid, kind="stable")
    s_mid, rate = s_mid[o], rate[o]
    k = int(np.argmax(rate))
    s_peak = parabola_peak(s_mid, rate, k)
    refraction = sc.point(s_peak)
    phi1, phi2 = sc.angles(refraction)

    iv = np.unique(edges)
    s_v = sc.s_of(xy[iv])
    o = np.argsort(s_v, kind="stable")
    s_v, u_v = s_v[o], u[iv][o]
    zero = None
    neg = u_v < 0
    ch = np.nonzero((neg[:-1] != neg[1:]) & (s_v[1:] > s_v[:-1]))[0]
    if len(ch):
        i = ch[0]
        s0, s1, u0, u1 = s_v[i], s_v[i + 1], u_v[i], u_v[i + 1]
        zero = sc.point(s0 + (s1 - s0) * (-u0) / (u1 - u0))
    crosses = zero is not None

    path = np.array(exact["vertices"], dtype=float)
    P = xy[tri]
    l1 = l1_error(P, u[tri], path, V) / (V * R)

    deg = math.degrees
    out = {
        "zone_crosses_interface": crosses,
        "phi1_deg": deg(phi1) if crosses else None,
        "phi2_deg": deg(phi2) if crosses else None,
        "refraction_point": refraction.tolist() if crosses else None,
        "sin_ratio": math.sin(phi1) / math.sin(phi2) if crosses and phi2 != 0 else None,
        "max_shear_rate": float(rate[k]),
        "zero_crossing": zero.tolist() if crosses else None,
        "dissipation": dissipation,
        "vertices": int(len(xy)),
        "cells": int(len(tri)),
    }
    err = {}
    if exact.get("path") == "crossing" and crosses and exact.get("refraction_point"):
        ex = np.array(exact["refraction_point"], dtype=float)
        err["phi1_deg"] = deg(phi1) - float(exact["phi1_deg"])
        err["phi2_deg"] = deg(phi2) - float(exact["phi2_deg"])
        err["refraction_point_over_R"] = float(np.linalg.norm(refraction - ex)) / R
        err["zero_crossing_over_R"] = float(np.linalg.norm(zero - ex)) / R
    if exact.get("dissipation"):
        err["dissipation_relative"] = (dissipation - exact["dissipation"]) / exact["dissipation"]
    err["u_l1"] = float(l1)
    out["errors"] = err
    out["exact"] = exact
    return out


def main(argv):
    args = [a for a in argv[1:]]
    out_file = None
    if "--out" in args:
        i = args.index("--out")
        out_file = args[i + 1]
        del args[i:i + 2]
    if len(args) != 2:
        sys.stderr.write(__doc__)
        return 2
    d, exact_file = args
    with open(exact_file) as f:
        exact = json.load(f)
    if "exact" in exact and "vertices" not in exact:
        exact = exact["exact"]
    with open(os.path.join(d, "peer.json")) as f:
        peer = json.load(f)
    xy, u, tri, mat = read_solution(os.path.join(d, "solution.txt"))
    if len(xy) != peer.get("vertices", len(xy)) or len(tri) != peer.get("triangles", len(tri)):
        raise ValueError("solution.txt and peer.json disagree on the mesh size")
    summary = measure(xy, u, tri, mat, peer["parameters"], exact)
    summary["peer"] = peer
    summary["wall_seconds"] = peer.get("solve_seconds")
    out_file = out_file or os.path.join(d, "summary.json")
    tmp = out_file + ".tmp"
    with open(tmp, "w") as f:
        json.dump(summary, f, indent=2, sort_keys=True)
        f.write("\n")
    os.replace(tmp, out_file)
    e = summary["errors"]
    print(f"{peer.get('peer')}: vertices {summary['vertices']}, phi1 {summary['phi1_deg']}, "
          f"phi2 {summary['phi2_deg']}, errors phi1 {e.get('phi1_deg')}, phi2 {e.get('phi2_deg')}, "
          f"point {e.get('refraction_point_over_R')}, u_l1 {e['u_l1']}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
