#!/usr/bin/python3
"""Markdown table of measured peer runs: table.py DIR... (each with summary.json)."""
import json
import sys

print("| peer | options | vertices | iterations | solve s | phi1 err deg | phi2 err deg "
      "| point err / R | u_l1 | dissipation rel. err |")
print("|---|---|---|---|---|---|---|---|---|---|")
for d in sys.argv[1:]:
    s = json.load(open(d + "/summary.json"))
    p, e = s["peer"], s["errors"]
    q = p["parameters"]
    if p["peer"] == "freefem-regularised":
        opt = f"h={q['h']:g} adapt={q['adapt']}" + (
            f" adapteach={q['adapteach']}" if q.get("adapteach") else "") + (
            f" err={q['adapterr']:g} hmin={q['hmin']:g}" if q["adapt"] else "") + f" epsfinal={q['epsfinal']:g}"
    else:
        opt = f"h={q['h']:g} r={q['r']:g} tol={q['tol']:g} max={q['iterations']}"
    fmt = lambda k: f"{e[k]:+.3f}" if e.get(k) is not None else "-"
    print(f"| {p['peer']} | {opt} | {s['vertices']} | {p['iterations']} | {p['solve_seconds']:.2f} "
          f"| {fmt('phi1_deg')} | {fmt('phi2_deg')} | {e.get('refraction_point_over_R', float('nan')):.1e} "
          f"| {e['u_l1']:.4f} | {e['dissipation_relative']:+.4f} |")
