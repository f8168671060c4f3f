#!/usr/bin/env bash
# facet batch at database scale on this machine (issue 13): N materials (default 20) written by
# `facet measure --preset small` — conductors, dielectrics, plastics, Lambertians, Morpho; RGB
# and spectral; isotropic and anisotropic — are fitted with PRESET (default `default`)
#   1. one after another with `facet fit` (every core: what one machine does without batch),
#   2. as a SLURM job array with its dependent summary on a single-node cluster started here
#      (scripts/slurm-cluster.sh), timed from the first sbatch to the summary's end,
#   3. through GNU parallel (run-local.sh),
# and the wall times, their ratios and the sum of the fits' own times are printed. Then
# scenes/default.json at 64 spp is rendered as 4 SLURM array tasks merged by the dependent
# job, against one render of all 64 samples (facet compare: the relative difference).
# Usage (root, build/bin/facet built): bench/batch-scale.sh [N] [PRESET] [CPUS_PER_TASK]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
facet="$root/build/bin/facet"
n="${1:-20}"
preset="${2:-default}"
cpus="${3:-1}"
work="$root/out/batch-scale"
rm -rf "$work"
mkdir -p "$work/mats"
cd "$work"

models=(
  "ggx_conductor metal=gold alpha=0.1" "ggx_conductor metal=silver alpha=0.3" "ggx_conductor metal=copper alpha_x=0.1 alpha_y=0.4"
  "beckmann_conductor metal=aluminium alpha=0.2" "beckmann_conductor metal=gold alpha=0.5" "ggx_dielectric ior=1.5 alpha=0.1"
  "ggx_dielectric ior=1.7 cauchy_b=0.01 alpha=0.3" "beckmann_dielectric ior=1.4 alpha=0.2" "plastic alpha=0.05 albedo=0.3"
  "plastic alpha=0.2 albedo=0.7" "lambertian albedo=0.5" "lambertian albedo=0.9" "morpho" "morpho alpha_x=0.15 alpha_y=0.3"
  "ggx_conductor metal=aluminium alpha=0.05" "beckmann_conductor metal=silver alpha_x=0.3 alpha_y=0.1" "plastic alpha=0.1 ior=1.6"
  "ggx_dielectric ior=1.33 alpha=0.5" "ggx_conductor metal=copper alpha=0.25" "beckmann_dielectric ior=1.6 alpha=0.05"
)
echo "== $n materials (facet measure --preset small)"
for ((i = 0; i < n; i++)); do
  spec=(${models[i % ${#models[@]}]})
  args=(--model "${spec[0]}")
  for kv in "${spec[@]:1}"; do args+=(--param "$kv"); done
  case $((i % 4)) in 1) args+=(--rgb) ;; 2) args+=(--isotropic) ;; esac
  "$facet" -q measure "${args[@]}" --preset small -o "mats/$(printf %02d "$i")-${spec[0]}.bsdf" > /dev/null
done
du -sh mats | sed 's/^/   /'

now() { date +%s.%N; }
sub() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", a - b }'; }
div() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a / b }'; }
echo "== 1. one after another: facet fit --preset $preset (every core)"
t0=$(now)
for f in mats/*.bsdf; do "$facet" -q fit "$f" -o "single-$(basename "$f" .bsdf).fbrdf" --preset "$preset" > /dev/null; done
t_seq=$(sub "$(now)" "$t0")
echo "   wall ${t_seq} s"

echo "== 2. SLURM: facet batch fit mats -o slurm --preset $preset --cpus-per-task $cpus; slurm/submit.sh"
"$root/scripts/slurm-cluster.sh" start "$work/cluster" > /dev/null
trap '"$root/scripts/slurm-cluster.sh" stop "$work/cluster"' EXIT
export SLURM_CONF="$work/cluster/slurm.conf"
"$facet" batch fit mats -o slurm --preset "$preset" --cpus-per-task "$cpus" > /dev/null
wait_jobs() {
  local ids
  ids=$(tr ' ' '\n' < "$1/logs/submitted.txt" | grep . | paste -sd,)
  while [ -n "$(squeue -h -j "$ids" -o %i 2>/dev/null)" ]; do sleep 0.2; done
}
t0=$(now)
slurm/submit.sh > /dev/null
wait_jobs slurm
t_slurm=$(sub "$(now)" "$t0")
tail -n 1 slurm/logs/summary.log | sed 's/^/   /'
tail -n 1 slurm/summary/summary.md | sed 's/^/   /'
echo "   wall ${t_slurm} s (first sbatch to the summary's end)"

echo "== 3. GNU parallel: facet batch fit mats -o local --preset $preset --emit list --jobs $(( $(nproc) / cpus )); local/run-local.sh"
"$facet" batch fit mats -o local --preset "$preset" --emit list --jobs $(( $(nproc) / cpus )) > /dev/null
t0=$(now)
local/run-local.sh > /dev/null
t_par=$(sub "$(now)" "$t0")
echo "   wall ${t_par} s"

echo "== 4. a 4-part render through SLURM: facet batch render scenes/default.json --parts 4 --spp 64 -o render"
"$facet" batch render "$root/scenes/default.json" --parts 4 --spp 64 -o render --cpus-per-task "$cpus" --mem 2048 --time 30 > /dev/null
t0=$(now)
render/submit.sh > /dev/null
wait_jobs render
t_render=$(sub "$(now)" "$t0")
cat render/logs/merge.log | sed 's/^/   /'
echo "   wall ${t_render} s"
"$facet" -q render "$root/scenes/default.json" --spp 64 -o single-render > /dev/null 2>&1
"$facet" -q compare render/merged/merged.exr single-render.exr -o merge-vs-single.png --json merge-vs-single.json > /dev/null
echo "   merged vs single render, relative luminance difference per pixel (merge-vs-single.json, \"object\"):"
sed -n '/"object"/,/}/p' merge-vs-single.json | grep -E '"(max|mean|p99)"' | sed 's/^ */     /'

echo "== summary ($n materials, preset $preset, $(nproc) cores)"
printf "   one after another %8.1f s\n   SLURM array        %8.1f s  (%sx)\n   GNU parallel       %8.1f s  (%sx)\n" \
  "$t_seq" "$t_slurm" "$(div "$t_seq" "$t_slurm")" "$t_par" "$(div "$t_seq" "$t_par")"
