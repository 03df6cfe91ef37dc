#!/usr/bin/python3
"""Synthetic test of measure_p1.py.

A P1 field is built on a fine gmsh mesh of the disk (with the interface
chord as a mesh line) from an imposed smooth band along a known polyline
A -> P -> B that crosses the interface at a known point P:

    u = V/2 tanh(d / w),   d = signed distance to the polyline (> 0 above).

measure_p1.py must return P as the refraction point and as the zero
crossing, the angles of P, the dissipation p V int mu ds of the polyline,
and u_l1 = w ln(2) L (L the polyline length: the integral of
1 - tanh(|d|/w) across the band is w ln 2 on each side), each to a
tolerance tied to the mesh size h.  It must also report a known error when
handed an exact reference that is shifted along the interface.

Usage: /usr/bin/python3 test_measure.py [h]   (needs gmsh; exit status 0 = pass)
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import measure_p1 as mp  # noqa: E402


def disk_mesh(alpha_deg, offset, h, workdir):
    """Triangles of the disk with the chord as a mesh line (gmsh)."""
    sc = mp.Scene(alpha_deg, offset)
    hc = math.sqrt(1 - offset ** 2)
    P = offset * sc.n + hc * sc.t
    M = offset * sc.n - hc * sc.t
    ang = lambda p: math.atan2(p[1], p[0]) % (2 * math.pi)
    br = sorted({0.0, math.pi, ang(P), ang(M)})
    nb = len(br)
    lines = [f"lc = {h};", "Point(1) = {0, 0, 0, lc};"]
    for i, b in enumerate(br):
        e = br[i + 1] if i + 1 < nb else br[0] + 2 * math.pi
        m = 0.5 * (b + e)
        lines.append(f"Point({10 + i}) = {{{math.cos(b)!r}, {math.sin(b)!r}, 0, lc}};")
        lines.append(f"Point({100 + i}) = {{{math.cos(m)!r}, {math.sin(m)!r}, 0, lc}};")
    for i in range(nb):
        lines.append(f"Circle({1000 + 2 * i}) = {{{10 + i}, 1, {100 + i}}};")
        lines.append(f"Circle({1001 + 2 * i}) = {{{100 + i}, 1, {10 + (i + 1) % nb}}};")
    ip, im = br.index(ang(P)), br.index(ang(M))
    lines.append(f"Line(2000) = {{{10 + im}, {10 + ip}}};")

    def arcs(a, b):
        out, i = [], a
        while i != b:
            out += [1000 + 2 * i, 1001 + 2 * i]
            i = (i + 1) % nb
        return out
    l1 = arcs(ip, im) + [2000]
    l2 = arcs(im, ip) + [-2000]
    lines += [f"Curve Loop(1) = {{{', '.join(map(str, l1))}}};",
              f"Curve Loop(2) = {{{', '.join(map(str, l2))}}};",
              "Plane Surface(1) = {1};", "Plane Surface(2) = {2};",
              "Physical Surface(1) = {1, 2};"]
    geo = os.path.join(workdir, "disk.geo")
    msh = os.path.join(workdir, "disk.msh")
    with open(geo, "w") as f:
        f.write("\n".join(lines) + "\n")
    subprocess.run(["gmsh", "-2", "-format", "msh2", "-v", "1", geo, "-o", msh],
                   check=True, stdout=subprocess.DEVNULL)
    with open(msh) as f:
        txt = f.read().split("\n")
    i = txt.index("$Nodes")
    n = int(txt[i + 1])
    nodes = np.array([list(map(float, l.split()[1:3])) for l in txt[i + 2:i + 2 + n]])
    ids = np.array([int(l.split()[0]) for l in txt[i + 2:i + 2 + n]])
    j = txt.index("$Elements")
    m = int(txt[j + 1])
    tri = []
    for l in txt[j + 2:j + 2 + m]:
        tok = l.split()
        if tok[1] == "2":
            ntag = int(tok[2])
            tri.append(list(map(int, tok[3 + ntag:6 + ntag])))
    index = np.zeros(ids.max() + 1, dtype=np.int64)
    index[ids] = np.arange(n)
    tri = index[np.array(tri)]
    # drop nodes in no triangle (the arcs' centre)
    used = np.unique(tri)
    remap = -np.ones(n, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return nodes[used], remap[tri], sc


def material(xy, tri, sc):
    cen = xy[tri].mean(axis=1)
    dA = sc.A @ sc.n - sc.c
    dB = sc.B @ sc.n - sc.c
    side1 = -1.0 if (dA < 0 or (dA == 0 and dB > 0)) else 1.0
    return np.where((cen @ sc.n - sc.c) * side1 > 0, 1, 2)


def main():
    h = float(sys.argv[1]) if len(sys.argv) > 1 else 0.008
    w = 4 * h                       # band half-width, resolved by the mesh
    V, p, mu1, mu2 = 0.01, 1000.0, 0.1, 0.37
    alpha, offset = 30.0, 0.0
    s_P = 0.2                       # the known crossing (not Snell's: any point)
    failures = []

    with tempfile.TemporaryDirectory() as tmp:
        xy, tri, sc = disk_mesh(alpha, offset, h, tmp)
        mat = material(xy, tri, sc)
        P = sc.point(s_P)
        path = np.array([sc.A, P, sc.B])
        d = mp.distance_to_path(xy, path) * np.where(mp.above_path(xy, path), 1.0, -1.0)
        u = V / 2 * np.tanh(d / w)
        phi1, phi2 = (math.degrees(x) for x in sc.angles(P))
        L = np.linalg.norm(P - sc.A) + np.linalg.norm(sc.B - P)
        exact = {"path": "crossing", "phi1_deg": phi1, "phi2_deg": phi2,
                 "refraction_point": P.tolist(), "vertices": path.tolist(),
                 "dissipation": p * V * (mu1 * np.linalg.norm(P - sc.A) + mu2 * np.linalg.norm(sc.B - P))}
        params = {"alpha": alpha, "offset": offset, "mu1": mu1, "mu2": mu2, "V": V, "p": p, "R": 1.0}

        t0 = time.perf_counter()
        m = mp.measure(xy, u, tri, mat, params, exact)
        dt = time.perf_counter() - t0
        e = m["errors"]
        print(f"mesh h = {h}: {len(xy)} vertices, {len(tri)} triangles; measure took {dt:.2f} s")
        print(json.dumps(e, indent=1))

        def check(name, value, tol):
            ok = abs(value) <= tol
            print(f"  {'ok  ' if ok else 'FAIL'} {name}: {value:.3e} (tolerance {tol:.3e})")
            if not ok:
                failures.append(name)

        # Position: the band meets the interface at different angles on the
        # two sides of P, so |grad u| along the interface is an asymmetric
        # peak; a parabola through three samples h apart puts its vertex up
        # to h/2 off such a peak (the sampling bias of the method, shared
        # with shearzone's zone.cc).  The zero crossing, linear between
        # vertices, is far better.  Angles: the position bar seen from A, B.
        check("refraction point", e["refraction_point_over_R"], h / 2)
        check("zero crossing", e["zero_crossing_over_R"], h / 20)
        r1, r2 = np.linalg.norm(P - sc.A), np.linalg.norm(P - sc.B)
        check("phi1", e["phi1_deg"], math.degrees(h / 2 / r1))
        check("phi2", e["phi2_deg"], math.degrees(h / 2 / r2))
        # The discrete dissipation of the smooth band equals p V int mu ds up
        # to the band's ends at the wall and its kink at P: O(w) relative.
        check("dissipation", e["dissipation_relative"], w)
        # u_l1 against w ln2 L; the ends and the kink give O(w^2) corrections,
        # the P1 interpolation of the tanh profile O((h/w)^2) of the value.
        l1_model = w * math.log(2) * L
        check("u_l1 / (w ln2 L) - 1", m["errors"]["u_l1"] / l1_model - 1, 0.05)
        check("sin ratio of the measured angles",
              m["sin_ratio"] / (math.sin(math.radians(phi1)) / math.sin(math.radians(phi2))) - 1, 0.02)

        # A reference shifted by 5 h along the interface must show up as an
        # error of 5 h (the measurement is compared, not copied).
        shifted = dict(exact)
        Q = sc.point(s_P + 5 * h)
        shifted["refraction_point"] = Q.tolist()
        shifted["vertices"] = [sc.A.tolist(), Q.tolist(), sc.B.tolist()]
        es = mp.measure(xy, u, tri, mat, params, shifted)["errors"]
        check("shifted reference reports 5 h", es["refraction_point_over_R"] - 5 * h, h / 2)
        # u_l1 against an independent Monte Carlo integral of the smooth
        # field (not its P1 interpolant) for both references, with u_exact
        # from np.interp of the polyline (a graph over x here).
        rng = np.random.default_rng(12345)
        nmc = 1_000_000
        rr = np.sqrt(rng.random(nmc))
        th = 2 * np.pi * rng.random(nmc)
        pts = np.stack([rr * np.cos(th), rr * np.sin(th)], axis=1)
        for name, pth, l1 in (("exact", path, e["u_l1"]),
                              ("shifted", np.array(shifted["vertices"]), es["u_l1"])):
            dd = mp.distance_to_path(pts, path) * np.where(
                pts[:, 1] > np.interp(pts[:, 0], path[:, 0], path[:, 1]), 1.0, -1.0)
            ue = np.where(pts[:, 1] > np.interp(pts[:, 0], pth[:, 0], pth[:, 1]), V / 2, -V / 2)
            mc = math.pi * np.mean(np.abs(V / 2 * np.tanh(dd / w) - ue)) / V
            check(f"u_l1 ({name} reference) / Monte Carlo - 1", l1 / mc - 1, 0.03)
        if not es["u_l1"] > e["u_l1"] + 0.005:
            print("  FAIL u_l1 does not grow for the shifted reference")
            failures.append("u_l1 shifted")
        if len(tri) > 50000 and dt > 2.0:
            print(f"  FAIL measure too slow: {dt:.2f} s for {len(tri)} triangles")
            failures.append("speed")

    if failures:
        print("FAILED:", ", ".join(failures))
        return 1
    print("measure_p1 synthetic test passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
