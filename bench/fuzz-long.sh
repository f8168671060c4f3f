#!/usr/bin/env bash
# The fuzz targets run long, on demand (issue 11's goal: ≥ 10^7 executions per parser with no
# crash): scripts/fuzz.sh with SECONDS per target (default 3600), $(nproc) targets at a time.
# Usage: bench/fuzz-long.sh [SECONDS_PER_TARGET] [TARGET ...]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-3600}"
shift || true
exec "$root/scripts/fuzz.sh" "$seconds" "$@"
