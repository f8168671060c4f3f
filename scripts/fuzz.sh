#!/usr/bin/env bash
# Build the libFuzzer targets of fuzz/ (clang, ASan + UBSan, FACET_FUZZ=ON) into build-fuzz/
# (or $FACET_FUZZ_BUILD_DIR) and run each for a bounded time, $(nproc) at a time, starting
# from its seeds (fuzz/corpus/T) and saved crash inputs (fuzz/regression/T); what the run
# adds to the corpus stays in the build folder. Prints executions per target; a crash, leak,
# sanitizer report or timeout fails the script and leaves the input in
# BUILD/crashes/T/ — fix it, then copy the input into fuzz/regression/T/ (the default test
# suite replays that folder: tests/fuzz/).
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET (default 45)] [TARGET ...]   (targets: rgl merl merl_reduced fbrdf scene obj exr exr_header)
#        scripts/fuzz.sh --make-seeds    (rewrite the binary seeds of fuzz/corpus with fuzz_make_seeds)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${FACET_FUZZ_BUILD_DIR:-$root/build-fuzz}"
"$root/scripts/setup-fuzz-deps.sh"
CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFACET_FUZZ=ON >/dev/null
cmake --build "$build" --parallel "$(nproc)"
if [ "${1:-}" = "--make-seeds" ]; then
  ASAN_OPTIONS=detect_leaks=0 "$build/bin/fuzz_make_seeds" "$root/fuzz/corpus"
  exit 0
fi
seconds="${1:-45}"
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(rgl merl merl_reduced fbrdf scene obj exr exr_header)

run_one() {  # target seconds root build
  local t="$1" s="$2" root="$3" build="$4"
  local dirs=("$root/fuzz/corpus/$t" "$root/fuzz/regression/$t") seeds=() d
  # the header walk also starts from the EXR target's seeds and saved inputs
  [ "$t" = exr_header ] && dirs+=("$root/fuzz/corpus/exr" "$root/fuzz/regression/exr")
  for d in "${dirs[@]}"; do [ -d "$d" ] && seeds+=("$d"); done
  local work="$build/corpus/$t" crashes="$build/crashes/$t" log="$build/logs/fuzz_$t.log"
  mkdir -p "$work" "$crashes" "$(dirname "$log")"
  local dict=()
  case "$t" in
    scene) dict=(-dict="$root/fuzz/dict/scene.dict") ;;
    obj) dict=(-dict="$root/fuzz/dict/obj.dict") ;;
    exr | exr_header) dict=(-dict="$root/fuzz/dict/exr.dict") ;;
  esac
  local rc=0
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/bin/fuzz_$t" -max_total_time="$s" -timeout=20 -rss_limit_mb=3072 -max_len=8192 -print_final_stats=1 \
    -artifact_prefix="$crashes/" "${dict[@]}" "$work" "${seeds[@]}" \
    >"$log" 2>&1 || rc=$?
  local runs
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  if [ "$rc" -ne 0 ]; then
    echo "fuzz_$t: FAILED (exit $rc) after ${runs:-?} executions; input in $crashes/, log $log"
    grep -E "ERROR|SUMMARY|Test unit written|uncaught|deadly signal" "$log" | head -8 | sed 's/^/  /'
    return 1
  fi
  echo "fuzz_$t: ${runs:-?} executions in ${s} s, no crash (corpus $(ls "$work" | wc -l) inputs)"
}
export -f run_one
printf '%s\n' "${targets[@]}" | xargs -P "$(nproc)" -I{} bash -c 'run_one "$@"' _ {} "$seconds" "$root" "$build"
