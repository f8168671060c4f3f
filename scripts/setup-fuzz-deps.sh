#!/usr/bin/env bash
# Install what the fuzz build needs beyond scripts/setup-deps.sh: clang, its sanitizer and
# libFuzzer runtimes (libclang-rt-14-dev) and llvm-symbolizer (readable crash stacks), from
# Debian 12 packages. Only calls apt-get when something is missing.
set -euo pipefail
"$(dirname "$0")/setup-deps.sh" clang libclang-rt-14-dev llvm
