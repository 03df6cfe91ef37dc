#!/usr/bin/env bash
# Cost per particle-step against N: the benchmark's dense sheared box at
# N = 4000 ... 128000 on one thread in shearzone and, from the same exported
# system, in LAMMPS (1 process), two rounds, best of each.
# usage: results/dem-benchmark/scaling.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
out=results/dem-benchmark
build/bin/shearzone bench dem --sizes 4000,8000,16000,32000,64000,128000 \
  --steps 1000 --repeat 2 --one-thread > "$out/scaling.txt.tmp" 2>&1
echo "load average after the run: $(cut -d' ' -f1-3 /proc/loadavg) ($(nproc) cores)" \
  >> "$out/scaling.txt.tmp"
mv "$out/scaling.txt.tmp" "$out/scaling.txt"
cat "$out/scaling.txt"
