#!/usr/bin/env bash
# The spectral pack's frontier on the main job's Morpho file (issue 20): `facet pack` at each
# rank, then the bundled Morpho scene rendered with the file and with each pack (independent
# seeds, SPP samples each) and compared on the bunny's pixels with the noise removed
# (`facet compare --bias-map`: (B − A)² − Var A − Var B, relative; the interval is ±2 standard
# errors). The factored model's `default` and `fine` fits of the file (from the main job's fit
# cache, if there) are rendered and compared the same way, so the figures are like for like.
# Then the corrected fits of CORRECTED (default tiny+c2,tiny+c4,tiny+c8,tiny+c16,default+c8,
# default+c16; empty: none): the preset's fit from the main job's cache, `facet pack --fit`.
# Ratios are to the whole file (195 bands; the fits hold the film's 144: `facet run`'s frontier
# gives the like-for-like ratio).
# Usage: [CORRECTED=LIST] bench/pack-frontier.sh [RANKS (default 2,3,4,6,8)] [SPP (default 256)] [WORK (default out/pack-frontier)]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
ranks="${1:-2,3,4,6,8}"
spp="${2:-256}"
work="$(realpath -m "${3:-$root/out/pack-frontier}")"  # absolute: the scenes name their outputs by it
facet="$root/build/bin/facet"
file="$root/out/morpho.bsdf"
[ -x "$facet" ] || FACET_TARGET=facet "$root/scripts/build.sh"
[ -s "$file" ] || "$facet" measure --model morpho --preset database -o "$file"
mkdir -p "$work"
# A scene of the bundled Morpho scene with the wing's material replaced (absolute paths).
scene() {  # NAME MATERIAL_JSON [mask]
  python3 - "$root/scenes/morpho.json" "$work/$1.json" "$2" "$work/$1" "$root/scenes/meshes/bunny.obj" "${3:-}" <<'PY'
import json, sys
src, dst, material, output, mesh, mask = sys.argv[1:7]
s = json.load(open(src))
s["shapes"][0]["file"] = mesh
s["materials"]["wing"] = json.loads(material)
s["film"]["output"] = output
if mask:  # the bunny black under a uniform white sky, no ground: the object mask, inverted
    s["shapes"] = s["shapes"][:1]
    s["environment"] = {"type": "constant", "radiance": 1}
json.dump(s, open(dst, "w"), indent=1)
PY
}
scene mask '{"type": "diffuse", "reflectance": 0}' mask
"$facet" -q render "$work/mask.json" --spp 16 > /dev/null
oiiotool "$work/mask.exr" --ch R,G,B --mulc -1 --addc 1 -o "$work/object_mask.exr"
scene reference "{\"type\": \"measured\", \"file\": \"$file\"}"
"$facet" -q render "$work/reference.json" --spp "$spp" --seed 1 > /dev/null
row() {  # NAME LABEL SIZE_BYTES: one table row from NAME's comparison against the reference
  "$facet" -q compare "$work/reference.exr" "$work/$1.exr" --mask "$work/object_mask.exr" \
    --bias-map "$work/$1_bias.png" --json "$work/$1.cmp.json" > /dev/null
  python3 - "$work/$1.cmp.json" "$2" "$3" "$(stat -c %s "$file")" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))["compression_error"]["object"]
size, whole = int(sys.argv[3]), int(sys.argv[4])
lo, hi = j["interval_95"]
print(f"| {sys.argv[2]} | {size / 1e3:.1f} kB | {whole / size:.0f}x | {100 * j['compression_error_rms']:.2f} % "
      f"[{100 * lo:.2f}, {100 * hi:.2f}] | {100 * j['noise_rms']:.1f} % |")
PY
}
compare() {  # NAME SIZE_BYTES: render NAME's scene (seed 2), then its row
  "$facet" -q render "$work/$1.json" --spp "$spp" --seed 2 > /dev/null
  row "$1" "$1" "$2"
}
echo "Morpho ($file), $spp spp per render, object pixels, noise removed:"
echo "| material | size | ratio to the file | image error [95 %] | noise (rel. RMS) |"
echo "|---|---|---|---|---|"
for preset in default fine; do
  fit=$(ls "$root"/out/run/cache/morpho."$preset".*.fbrdf 2>/dev/null | head -1 || true)
  [ -n "$fit" ] || continue
  scene "$preset" "{\"type\": \"fbrdf\", \"file\": \"$fit\"}"
  compare "$preset" "$(stat -c %s "$fit")"
done
for k in ${ranks//,/ }; do
  "$facet" -q pack "$file" -o "$work/pack$k.bsdf" --rank "$k" > "$work/pack$k.txt"
  scene "pack$k" "{\"type\": \"measured\", \"file\": \"$work/pack$k.bsdf\"}"
  compare "pack$k" "$(stat -c %s "$work/pack$k.bsdf")"
done
# Corrected fits (compress/corrected_fit.h): each PRESET+cM of CORRECTED, the preset's fit from
# the main job's cache seen through the file's parameterisation, luminance correction M x M.
for entry in $(echo "${CORRECTED-tiny+c2,tiny+c4,tiny+c8,tiny+c16,default+c8,default+c16}" | tr , ' '); do
  preset=${entry%%+c*}
  m=${entry##*+c}
  fit=$(ls "$root"/out/run/cache/morpho."$preset".*.fbrdf 2>/dev/null | head -1 || true)
  [ -n "$fit" ] || { echo "$entry: no $preset fit in out/run/cache (run scripts/main-job.sh first)"; continue; }
  "$facet" -q pack "$file" -o "$work/$entry.bsdf" --fit "$fit" --correction "$m" > "$work/$entry.txt"
  scene "$entry" "{\"type\": \"fbrdf\", \"file\": \"$work/$entry.bsdf\"}"
  compare "$entry" "$(stat -c %s "$work/$entry.bsdf")"
done
