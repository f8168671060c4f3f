#!/usr/bin/env bash
# Install what the fuzz build needs beyond scripts/setup-deps.sh: clang, its sanitizer and
# libFuzzer runtimes (libclang-rt-14-dev) and llvm-symbolizer (readable crash stacks), from
# Debian 12 packages. Only calls apt-get when something is missing.
set -euo pipefail
"$(dirname "$0")/setup-deps.sh"
PACKAGES=(clang libclang-rt-14-dev llvm)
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
