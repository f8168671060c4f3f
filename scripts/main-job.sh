#!/usr/bin/env bash
# The main job on the bundled Morpho scene (scenes/morpho.json):
#  1. install what is missing and build facet (Release);
#  2. measure the Morpho-like anisotropic spectral material at the `database` preset into
#     out/morpho.bsdf (virtual acquisition, ~111 MB; skipped if the file exists);
#  3. `facet run`: fit it with the default compression preset (cached in out/run/cache by
#     content hash), render measured and compressed, compare, sweep spp, and (--frontier all)
#     do the same with every preset — tiny, default, fine and paper — and with the rank-6
#     spectral pack and the corrected fits tiny+c4, tiny+c8, tiny+c16 for the size–error
#     frontier; write the report. The renders compared are of 256 spp against a 1024-spp
#     measured render, so that errors of about 1 % are resolved (at 64 against 256 the
#     intervals of the corrected fits reach zero); the spp sweep goes to 64. The frontier's fits
#     take most of the time (about 3 minutes on 2 cores the first time; cached after that).
# Usage: scripts/main-job.sh [OUT_DIR]   (default: out/run)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
FACET_TARGET=facet "$root/scripts/build.sh"
facet="$root/build/bin/facet"
out="${1:-$root/out/run}"
mkdir -p "$root/out"
if [ ! -s "$root/out/morpho.bsdf" ]; then
  "$facet" measure --model morpho --preset database -o "$root/out/morpho.bsdf"
fi
"$facet" info "$root/out/morpho.bsdf"
"$facet" run "$root/scenes/morpho.json" -o "$out" --spp 256 --truth-spp 1024 --sweep-max 64 --frontier all
echo "facet: main job done; open $out/report.md (images, heatmap, plots in $out)"
