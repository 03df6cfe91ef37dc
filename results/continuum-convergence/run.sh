#!/usr/bin/env bash
# Convergence of the zone position with the finest cell size, Q2 elements,
# down to a zone cell size near 1e-4 R: the default scene (alpha = 30 deg)
# and a grazing one (alpha = 60 deg), every cycle converged to the final
# tolerance. Regenerates alpha-30/ and alpha-60/ next to this script.
#   usage: results/continuum-convergence/run.sh [SHEARZONE]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
exe="${1:-$here/../../build/bin/shearzone}"
scene="$here/../../continuum/scenes/default.prm"
study() {
  local name="$1"; shift
  { cat "$scene"; printf '%s\n' "$@"
    printf 'subsection Output\n set Directory = %s\n set Verbosity = 0\n set Write fields = false\nend\n' "$here/$name"; } > "$here/$name.prm"
  "$exe" study refinement "$here/$name.prm" | grep "cycle"
  rm -rf "$here/$name.previous" "$here/$name/cells.csv"
  echo "$name: $(grep -c '^[0-9]' "$here/$name/refinement.csv") cycles"
}
common=('subsection Mesh refinement' ' set Adaptive cycles = 8' 'end'
        'subsection Nonlinear solver' ' set Intermediate tolerance = 1e-8'
        ' set Tolerance = 1e-8' ' set Final regularisation = 1e-6' 'end')
study alpha-30 "${common[@]}"
study alpha-60 "${common[@]}" 'subsection Geometry' ' set Interface angle = 60' 'end'
