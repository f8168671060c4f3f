#!/usr/bin/env bash
# The main job on the bundled default scene. For now (issue 2): measure the bundled Morpho-like
# material into an RGL file and describe it; later issues turn this into the full scene run.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/build.sh"
out="${1:-$root/out}"
mkdir -p "$out"
"$root/build/bin/facet" measure --model morpho --preset database -o "$out/morpho.bsdf"
"$root/build/bin/facet" info "$out/morpho.bsdf"
echo "facet: outputs in $out"
