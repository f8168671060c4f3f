#!/usr/bin/env bash
# Configure and build facet (Release) into build/ (or $FACET_BUILD_DIR); extra arguments go
# to cmake's configure step, e.g. -DFACET_SANITIZE=ON. FACET_TARGET builds one target only
# (the main job builds just the `facet` executable).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup-deps.sh"
build="${FACET_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE="${FACET_BUILD_TYPE:-Release}" "$@" >/dev/null
cmake --build "$build" --parallel "$(nproc)" ${FACET_TARGET:+--target "$FACET_TARGET"}
