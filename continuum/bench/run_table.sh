#!/bin/bash
# The measurements of README.md's table, one after the other:
#   continuum/bench/run_table.sh OUTDIR [NAME...]
# Each run goes to OUTDIR/NAME (solution.txt, peer.json, summary.json); the
# table is printed by table.py at the end.  Without NAMEs, all runs.
set -u
HERE="$(cd "$(dirname "$0")" && pwd)"
OUT="$1"; shift
PY=/usr/bin/python3
FF="FreeFem++-nw -nw -v 0 $HERE/freefem/antiplane_regularised.edp"
ALG2="$HERE/rheolef/antiplane_alg2"
export OMP_NUM_THREADS=1
declare -A RUN=(
  [ff-h0.05]="$FF -h 0.05"
  [ff-h0.025]="$FF -h 0.025"
  [ff-h0.0125]="$FF -h 0.0125"
  [ff-h0.05-adapt2]="$FF -h 0.05 -adapt 2"
  [ff-h0.05-adapt4]="$FF -h 0.05 -adapt 4"
  [ff-h0.05-adapt4-err0.003]="$FF -h 0.05 -adapt 4 -adapterr 0.003"
  [ff-h0.025-eps0.001]="$FF -h 0.025 -epsfinal 0.001"
  [ff-h0.05-adapt6]="$FF -h 0.05 -adapt 6"
  [ff-h0.05-adapteach1-adapt2]="$FF -h 0.05 -adapteach 1 -adapt 2"
  [ff-h0.05-adapteach1-adapt2-eps1e-3]="$FF -h 0.05 -adapteach 1 -adapt 2 -epsfinal 0.001"
  [ff-h0.05-adapt4-err0.001]="$FF -h 0.05 -adapt 4 -adapterr 0.001"
  [ff-h0.025-adapt4-err0.003]="$FF -h 0.025 -adapt 4 -adapterr 0.003"
  [ff-h0.05-adapt4-err0.003-eps0.001]="$FF -h 0.05 -adapt 4 -adapterr 0.003 -epsfinal 0.001"
  [alg2-h0.05-r0.01]="$ALG2 -h 0.05 -r 0.01 -tol 1e-3 -iterations 2000"
  [alg2-h0.05-r0.01-tol1e-4]="$ALG2 -h 0.05 -r 0.01 -tol 1e-4 -iterations 5000"
  [alg2-h0.025-r0.005]="$ALG2 -h 0.025 -r 0.005 -tol 1e-3 -iterations 2000"
  [alg2-h0.025-r0.02-1000it]="$ALG2 -h 0.025 -r 0.02 -tol 0 -iterations 1000 -allow-unconverged 1"
  [alg2-h0.025-r0.005-tol3e-4]="$ALG2 -h 0.025 -r 0.005 -tol 3e-4 -iterations 5000"
  [alg2-h0.0125-r0.0025]="$ALG2 -h 0.0125 -r 0.0025 -tol 1e-3 -iterations 3000"
)
NAMES=("$@")
[ ${#NAMES[@]} = 0 ] && NAMES=(ff-h0.05 ff-h0.025 ff-h0.0125 ff-h0.05-adapt2 ff-h0.05-adapt4
  ff-h0.05-adapt4-err0.003 ff-h0.025-eps0.001 alg2-h0.05-r0.01 alg2-h0.05-r0.01-tol1e-4
  alg2-h0.025-r0.005 alg2-h0.025-r0.02-1000it alg2-h0.025-r0.005-tol3e-4 alg2-h0.0125-r0.0025)
dirs=()
for n in "${NAMES[@]}"; do
  d="$OUT/$n"
  echo "== $n: ${RUN[$n]} -out $d"
  if ${RUN[$n]} -out "$d" > "$OUT/$n.log" 2>&1 && "$PY" "$HERE/measure_p1.py" "$d" "$HERE/exact_default.json" > /dev/null; then
    dirs+=("$d")
  else
    echo "   failed: $(tail -2 "$OUT/$n.log")"
  fi
done
"$PY" "$HERE/table.py" "${dirs[@]}"
