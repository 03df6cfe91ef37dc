# The probes' common start (sourced, after `set -euo pipefail` and with
# default_rounds set): the shearzone binary ($1, default the build's), the
# rounds ($2), a temporary directory removed on exit, and the cache-line
# ping-pong probe built into it.
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
exe="${1:-$here/../../../build/bin/shearzone}"
rounds="${2:-$default_rounds}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
g++ -O2 -pthread "$here/pingpong.cc" -o "$tmp/pingpong"
