#!/usr/bin/env bash
# Does the 2-way speed-up at N = 4000 follow the latency between the two
# cores? Each round measures the cache-line round trip between two threads
# (pingpong.cc), then `bench dem --sizes 4000 --repeat 2` (1 and 2
# threads, LAMMPS on 1 and 2 MPI processes), and prints one line.
#   usage: results/dem-benchmark/probe/latency.sh [SHEARZONE] [ROUNDS]
set -euo pipefail
default_rounds=20
source "$(dirname "$0")/common.sh"
echo "revision $("$exe" version); time, round trip, shearzone 1 and 2 threads (particle-steps/s), speed-ups (best of 2 each)"
for r in $(seq "$rounds"); do
  rt="$("$tmp/pingpong" | grep -oE '[0-9]+ ns')"
  out="$("$exe" bench dem --sizes 4000 --steps 2000 --repeat 2)"
  rates="$(echo "$out" | grep -E 'best of' | grep -oE '1 thread [0-9.e+]+|2 threads [0-9.e+]+' | tr '\n' ' ')"
  speedups="$(echo "$out" | grep -E '^2-way speed-up' | cut -d: -f2)"
  echo "$(date -u +%T) round trip $rt | $rates|$speedups"
done
