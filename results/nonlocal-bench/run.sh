#!/usr/bin/env bash
# The nonlocal model's error against run time on the R = 40 r_min scene of
# system A (continuum/scenes/system_a_nonlocal.prm): the defaults, Q2 and
# Q3 at fixed cycles, Q2 on two processes, against the reference (Q3, five
# cycles). Regenerates bench.csv, bench.png and bench.txt next to this
# script; run from the repository root (the scene's calibration table is
# relative to it).
#   usage: results/nonlocal-bench/run.sh [SHEARZONE]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
exe="${1:-$here/../../build/bin/shearzone}"
"$exe" bench continuum continuum/scenes/system_a_nonlocal.prm --output "$here/out" | tee "$here/bench.txt"
cp "$here/out/bench.csv" "$here/out/bench.png" "$here/out/revision.txt" "$here/"
rm -rf "$here/out" "$here/out.previous"
