#!/usr/bin/env bash
# The longer cross-check of the DEM engine against LAMMPS (gran/hooke/history,
# nve/sphere): a frictional packing (volume fraction 0.58, mu = 0.5) of N
# spheres run for S/10, S/5, S/2 and S steps in both codes, in a periodic and in a
# Lees-Edwards box; largest differences of position, velocity, angular
# velocity and force over all spheres.
#   usage: results/dem-lammps-check/run.sh [N] [S]   (from the repository root)
set -euo pipefail
cd "$(dirname "$0")/../.."
n=${1:-4000}
s=${2:-5000}
out=results/dem-lammps-check
{
  echo "revision: $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- . ':!results' || echo -dirty)"
  echo "command: results/dem-lammps-check/run.sh $n $s"
  echo "lammps: $(lmp -h | grep -m1 'Large-scale')"
  SHEARZONE_LAMMPS_N=$n SHEARZONE_LAMMPS_STEPS=$s build/tests/test_dem_lammps \
    --gtest_also_run_disabled_tests --gtest_filter='LammpsLong.*' \
    | grep -E 'largest differences'
} > "$out/differences.txt.tmp"
mv "$out/differences.txt.tmp" "$out/differences.txt"
cat "$out/differences.txt"
