"""Compare the regression outputs before and after: continuum summaries
(every number but timings, angles to 1e-9 deg), DEM snapshots (datasets
bitwise), time series and summaries (every number but timings)."""
import json, os, sys, glob
import numpy as np, h5py
B, A = sys.argv[1], sys.argv[2]
TOL = float(sys.argv[3]) if len(sys.argv) > 3 else 0.
TIMING = ("wall_seconds", "seconds", "particle_steps_per_second", "revision", "cpu_seconds", "threads")
def walk(a, b, path, out):
    if isinstance(a, dict):
        for k in a:
            if any(t in k for t in TIMING): continue
            if k not in b: out.append(f"{path}/{k} missing after"); continue
            walk(a[k], b[k], path + "/" + k, out)
    elif isinstance(a, list):
        if len(a) != len(b): out.append(f"{path}: length {len(a)} vs {len(b)}"); return
        for i, (x, y) in enumerate(zip(a, b)): walk(x, y, f"{path}[{i}]", out)
    elif isinstance(a, (int, float)) and not isinstance(a, bool):
        tol = 1e-9 if path.endswith("_deg") else TOL
        if b is None or abs(a - b) > tol * max(1, abs(a)): out.append(f"{path}: {a!r} vs {b!r}")
    elif a != b: out.append(f"{path}: {a!r} vs {b!r}")
bad = 0
for d in sorted(os.listdir(f"{B}/out")):
    if d.endswith((".previous", ".partial")): continue
    out = []
    if not os.path.isdir(f"{A}/out/{d}"):
        print(f"{d}: not in {A}, left out")
        continue
    sj = f"{B}/out/{d}/summary.json"
    if os.path.exists(sj):
        walk(json.load(open(sj)), json.load(open(f"{A}/out/{d}/summary.json")), "", out)
    for h in sorted(glob.glob(f"{B}/out/{d}/*.h5")):
        g = h.replace(B, A, 1)
        with h5py.File(h) as x, h5py.File(g) as y:
            for name in x:
                if name not in y: out.append(f"{os.path.basename(h)}:{name} missing"); continue
                u, v = np.asarray(x[name]), np.asarray(y[name])
                if u.shape != v.shape or not np.array_equal(u.astype(np.float64), v.astype(np.float64), equal_nan=True):
                    out.append(f"{os.path.basename(h)}:{name} differs")
    for c in ("timeseries.csv",):
        f = f"{B}/out/{d}/{c}"
        if os.path.exists(f):
            x = np.genfromtxt(f, delimiter=",", names=True); y = np.genfromtxt(f.replace(B, A, 1), delimiter=",", names=True)
            for n in x.dtype.names:
                if n not in y.dtype.names or not np.array_equal(x[n], y[n], equal_nan=True): out.append(f"{c}:{n} differs")
    n5 = len(glob.glob(f"{B}/out/{d}/*.h5"))
    print(f"{d}: {'identical' if not out else 'DIFFERS'} (summary{', %d snapshots' % n5 if n5 else ''})")
    shown = [o for o in out if "_deg" in o.split(":")[0]] if "--deg" in sys.argv else out[:10]
    for o in shown[:10]: print("   ", o)
    bad += bool(out)
sys.exit(1 if bad else 0)
