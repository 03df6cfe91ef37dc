#!/usr/bin/env bash
# Refinement studies of the default scene: adaptive with the default eps,
# adaptive with eps = 1e-4 V/R, uniform, adaptive with 3 buffer layers, and
# adaptive with Q3 elements down to h = 1.1e-4 R.
# Regenerates the folders
# default-eps/, eps-1e-4/, uniform/, buffer-3/ and q3/ next to this script
# (Initial refinements = 1 of the 0.125 R coarse mesh: h = R/16 at the start,
# the resolutions of its README since 1050bb2).
#   usage: results/continuum-refinement-study/run.sh [SHEARZONE]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
exe="${1:-$here/../../build/bin/shearzone}"
scene="$here/../../continuum/scenes/default.prm"
study() {
  local name="$1"; shift
  { cat "$scene"; printf '%s\n' "$@"
    printf 'subsection Output\n set Directory = %s\n set Verbosity = 0\n set Write fields = false\nend\n' "$here/$name"; } > "$here/$name.prm"
  "$exe" study refinement "$here/$name.prm" > /dev/null
  rm -rf "$here/$name.previous" "$here/$name/cells.csv"
  echo "$name: $(grep -c '^[0-9]' "$here/$name/refinement.csv") cycles"
}
study default-eps 'subsection Mesh refinement' ' set Initial refinements = 1' ' set Adaptive cycles = 6' 'end'
study eps-1e-4 'subsection Mesh refinement' ' set Initial refinements = 1' ' set Adaptive cycles = 6' 'end' \
  'subsection Nonlinear solver' ' set Final regularisation = 1e-4' 'end'
study uniform 'subsection Mesh refinement' ' set Initial refinements = 1' ' set Strategy = uniform' ' set Target angle accuracy = 0' \
  ' set Adaptive cycles = 4' 'end'
# the band's room to move: 3 layers of cells around the zone instead of 1
study buffer-3 'subsection Mesh refinement' ' set Initial refinements = 1' ' set Buffer layers = 3' \
  ' set Adaptive cycles = 7' ' set Target angle accuracy = 0' 'end'
# Q3 elements, 8 cycles to a finest cell of 1.1e-4 R (meshes.py: Q3's
# centre line is at 1e-5 R and below from h = 5e-4 R on)
study q3 'subsection Mesh refinement' ' set Initial refinements = 1' ' set Polynomial degree = 3' \
  ' set Adaptive cycles = 8' ' set Target angle accuracy = 0' 'end'
