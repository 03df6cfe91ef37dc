#!/bin/bash
# Quick pipeline test of the two peers and measure_p1.py (a minute or less).
#   continuum/bench/test_peers.sh [WORKDIR]
# Runs each peer on the default scene at h = 0.05, measures it against
# exact_default.json and fails unless both angles are within 2 degrees of
# exact (a pipeline check, not an accuracy check: the peers reach 0.1 to
# 0.8 degrees there); checks that a run that cannot converge exits nonzero
# and leaves no solution.txt / peer.json; runs the synthetic test of
# measure_p1.py.  Exit status 0 = all passed.
set -u
HERE="$(cd "$(dirname "$0")" && pwd)"
WORK="${1:-$(mktemp -d /tmp/shearzone-peers.XXXXXX)}"
PY=/usr/bin/python3
EXACT="$HERE/exact_default.json"
export OMP_NUM_THREADS=1
fail=0
say() { echo "test_peers: $*"; }

check_angles() { # DIR TOLERANCE_DEG
  "$PY" - "$1" "$2" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1] + "/summary.json"))
tol = float(sys.argv[2])
e = s["errors"]
ok = s["peer"]["converged"] and s["zone_crosses_interface"] \
     and abs(e["phi1_deg"]) <= tol and abs(e["phi2_deg"]) <= tol
print(f"  {s['peer']['peer']}: phi1 error {e['phi1_deg']:+.3f}, phi2 error {e['phi2_deg']:+.3f} deg "
      f"(tolerance {tol}), point {e['refraction_point_over_R']:.4f} R, u_l1 {e['u_l1']:.4f}: "
      + ("ok" if ok else "FAIL"))
sys.exit(0 if ok else 1)
EOF
}

# --- FreeFem++ peer
if ! command -v FreeFem++-nw > /dev/null; then
  say "FAIL: FreeFem++-nw not found (apt-get install freefem++)"; fail=1
else
  d="$WORK/freefem"
  if FreeFem++-nw -nw -v 0 "$HERE/freefem/antiplane_regularised.edp" -h 0.05 -out "$d" \
       && "$PY" "$HERE/measure_p1.py" "$d" "$EXACT" > /dev/null; then
    check_angles "$d" 2 || fail=1
  else
    say "FAIL: FreeFem++ peer or its measurement failed"; fail=1
  fi
  d="$WORK/freefem-fail"
  if FreeFem++-nw -nw -v 0 "$HERE/freefem/antiplane_regularised.edp" -h 0.05 -maxnewton 2 \
       -out "$d" > /dev/null 2>&1; then
    say "FAIL: FreeFem++ peer with 2 Newton iterations per step exited 0"; fail=1
  elif [ -e "$d/solution.txt" ] || [ -e "$d/peer.json" ]; then
    say "FAIL: failed FreeFem++ run left output files"; fail=1
  else
    say "  freefem: a run that cannot converge exits nonzero and writes nothing: ok"
  fi
fi

# --- Rheolef peer
# ALG2 may name a binary built elsewhere (ctest passes the build's)
if [ -n "${ALG2:-}" ]; then :; else ALG2="$HERE/rheolef/antiplane_alg2"; fi
if [ "$ALG2" = "$HERE/rheolef/antiplane_alg2" ] && { [ ! -x "$ALG2" ] || [ "$ALG2" -ot "$HERE/rheolef/antiplane_alg2.cc" ]; }; then
  make -s -C "$HERE/rheolef" > "$WORK/make.log" 2>&1 || { say "FAIL: build of the Rheolef peer (see $WORK/make.log)"; fail=1; }
fi
if [ -x "$ALG2" ]; then
  d="$WORK/rheolef"
  if "$ALG2" -h 0.05 -r 0.01 -iterations 1000 -tol 1e-3 -out "$d" 2> "$WORK/rheolef.err" \
       && "$PY" "$HERE/measure_p1.py" "$d" "$EXACT" > /dev/null; then
    check_angles "$d" 2 || fail=1
  else
    say "FAIL: Rheolef peer or its measurement failed"; cat "$WORK/rheolef.err"; fail=1
  fi
  d="$WORK/rheolef-fail"
  if "$ALG2" -h 0.05 -iterations 5 -tol 1e-6 -out "$d" > /dev/null 2>&1; then
    say "FAIL: Rheolef peer with 5 iterations to 1e-6 exited 0"; fail=1
  elif [ -e "$d/solution.txt" ] || [ -e "$d/peer.json" ]; then
    say "FAIL: failed Rheolef run left output files"; fail=1
  else
    say "  rheolef: a run that cannot converge exits nonzero and writes nothing: ok"
  fi
fi

# --- the measurement itself
"$PY" "$HERE/test_measure.py" 0.01 > "$WORK/test_measure.log" 2>&1 \
  && say "  measure_p1 synthetic test: ok" \
  || { say "FAIL: measure_p1 synthetic test"; cat "$WORK/test_measure.log"; fail=1; }

[ $fail = 0 ] && say "all passed (outputs in $WORK)" || say "FAILED (outputs in $WORK)"
exit $fail
