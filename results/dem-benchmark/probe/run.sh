#!/usr/bin/env bash
# What the machine charges for the 2-thread DEM engine's communication,
# beside the engine itself: the cache-line round trip between the two
# cores, an OpenMP barrier, and whether the two cores compute
# independently (the 1-thread benchmark alone, then two copies at once,
# one pinned to each core), then the 2-thread benchmark.
#   usage: results/dem-benchmark/probe/run.sh [SHEARZONE] [ROUNDS]
set -euo pipefail
default_rounds=4
source "$(dirname "$0")/common.sh"
g++ -O2 -fopenmp "$here/barrier.cc" -o "$tmp/barrier"
"$tmp/pingpong"
"$tmp/barrier"
one() { OMP_NUM_THREADS=1 taskset -c "$1" "$exe" bench dem --sizes 4000 --lammps "" --one-thread |
          grep -oE '1 thread [0-9.e+]+' | cut -d' ' -f3; }
echo "revision $("$exe" version); 1-thread particle-steps/s at N = 4000, alone and two at once; then the 2-thread speed-up"
for r in $(seq "$rounds"); do
  alone="$(one 0)"
  one 0 > "$tmp/a" & one 1 > "$tmp/b"; wait
  speedup="$("$exe" bench dem --sizes 4000 --lammps "" | grep -oE 'speed-up [0-9.]+')"
  echo "$(date +%T) alone $alone | at once $(cat "$tmp/a") $(cat "$tmp/b") | 2 threads: $speedup"
done
