#!/usr/bin/env bash
# Error against run time and peak memory on the default scene: the solver's
# defaults, Q1/Q2/Q3 at fixed cycles, the FreeFem++ and the Rheolef peers.
# Regenerates bench.csv and bench.png next to this script.
#   usage: results/continuum-bench/run.sh [SHEARZONE]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
exe="${1:-$here/../../build/bin/shearzone}"
"$exe" bench continuum --output "$here/out" | tee "$here/bench.txt"
cp "$here/out/bench.csv" "$here/out/bench.png" "$here/"
rm -rf "$here/out" "$here/out.previous"
