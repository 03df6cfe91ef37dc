#!/usr/bin/env bash
# shearzone bench dem: the dense sheared box at N = 4000 and 32000 in
# shearzone (1 and 2 threads, and 1 thread pinned to each core) and in
# LAMMPS (1 process and 2 MPI processes), three rounds one after the other,
# best of each.
#   usage: results/dem-benchmark/run.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
out=results/dem-benchmark
build/bin/shearzone bench dem --sizes 4000,32000 --steps 2000 --repeat 3 --per-core \
  > "$out/bench.txt.tmp" 2>&1
echo "load average after the run: $(cut -d' ' -f1-3 /proc/loadavg) ($(nproc) cores)" \
  >> "$out/bench.txt.tmp"
mv "$out/bench.txt.tmp" "$out/bench.txt"
cat "$out/bench.txt"
