#!/usr/bin/env bash
# Build facet and run the default test suite (everything but the ctest label "slow").
# FACET_BUILD_DIR picks the build folder; arguments go to cmake's configure step;
# FACET_CTEST_EXCLUDE (a regular expression) leaves matching tests out (.ci/run's sanitizer stage).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${FACET_BUILD_DIR:-$root/build}"
FACET_BUILD_DIR="$build" "$root/scripts/build.sh" "$@"
cd "$build"
exclude=()
if [ -n "${FACET_CTEST_EXCLUDE:-}" ]; then exclude=(-E "$FACET_CTEST_EXCLUDE"); fi
ctest --output-on-failure -LE slow "${exclude[@]}" -j "$(nproc)"
