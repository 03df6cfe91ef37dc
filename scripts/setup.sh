#!/usr/bin/env bash
# Install what shearzone needs (Debian 12 packages), then configure and build
# it in ./build. Safe to run again: it installs only what is missing and
# rebuilds only what changed.
#   usage: scripts/setup.sh [BUILD_TYPE]   (Release by default)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake g++ make git ccache libdeal.ii-dev nlohmann-json3-dev
          libgtest-dev python3 python3-numpy python3-matplotlib openmpi-bin
          libopenblas0-serial freefem++ rheolef librheolef-dev gmsh time
          libhdf5-openmpi-dev lammps libeigen3-dev libcli11-dev chromium)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" \
    || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq \
    "${missing[@]}" > /dev/null
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE="${1:-Release}" > /dev/null
cmake --build build -j "$(nproc)"
echo "setup: built build/bin/shearzone"
