#!/usr/bin/env bash
# Install facet's build and run dependencies from Debian 12 packages, if any are missing.
# Safe to run repeatedly: it only calls apt-get when something is not installed. Arguments name
# further packages to install the same way (scripts/setup-fuzz-deps.sh).
set -euo pipefail
PACKAGES=(cmake ninja-build g++ pkg-config libembree-dev libopenimageio-dev openimageio-tools libtinyobjloader-dev
          libeigen3-dev catch2 libtbb-dev libcli11-dev nlohmann-json3-dev gnuplot-nox
          python3-dev python3-pybind11 python3-numpy python3-pytest python3-matplotlib "$@")
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "facet: installing missing packages: ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
