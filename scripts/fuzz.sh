#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz (clang++, ASan + UBSan + coverage) and runs each
# one for a fixed time, one after the other. Inputs that crash, leak, run out of memory or exceed
# the per-input timeout are kept as files; the script exits non-zero when a run found any.
# See docs/testing.md.
#
#   scripts/fuzz.sh [HARNESS...]     HARNESS: scenario, set, certificate (default: all three)
#
# Environment:
#   SECONDS_EACH  fuzzing time per harness (default 200: about 10 minutes for the three)
#   BUILD_DIR     build directory (default build-asan, shared with scripts/sanitize.sh)
#   FUZZ_OUT      where the grown corpora and the found inputs go (default BUILD_DIR/fuzz)
#   TIMEOUT       seconds after which one input counts as a hang (default 60)
#   JOBS          parallel build jobs (default 2)
# The committed seed corpora (tests/fuzz/corpus/HARNESS) are read, never written: new inputs go to
# FUZZ_OUT/corpus/HARNESS, found ones to FUZZ_OUT/found/HARNESS/{crash,leak,oom,timeout}-<sha1>.
set -euo pipefail
source_dir="$(cd "$(dirname "$0")/.." && pwd)"
build_dir="${BUILD_DIR:-$source_dir/build-asan}"
out="${FUZZ_OUT:-$build_dir/fuzz}"
seconds_each="${SECONDS_EACH:-200}"
timeout="${TIMEOUT:-60}"
jobs="${JOBS:-2}"
harnesses=("$@")
((${#harnesses[@]})) || harnesses=(scenario set certificate)
fuzz_dir="$source_dir/tests/fuzz"

if ! command -v clang++ >/dev/null; then
  echo "fuzz: clang++ is needed (Debian: apt-get install clang libclang-rt-14-dev libomp-dev)" >&2
  exit 2
fi
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
mkdir -p "$build_dir"
echo "fuzz: configuring $build_dir" >&2
# The same configuration as scripts/sanitize.sh with clang++, so that the two share one build.
cmake -S "$source_dir" -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  "${launcher[@]}" -DSLVS_SANITIZE=ON -DSLVS_BUILD_BENCH=OFF -DSLVS_BUILD_FUZZ=ON \
  >"$build_dir/fuzz-configure.log" 2>&1 || { cat "$build_dir/fuzz-configure.log" >&2; exit 1; }
targets=()
for h in "${harnesses[@]}"; do
  [[ -f "$fuzz_dir/fuzz_$h.cpp" ]] || { echo "fuzz: unknown harness '$h'" >&2; exit 2; }
  targets+=(--target "fuzz_$h")
done
echo "fuzz: building ${harnesses[*]} (-j$jobs)" >&2
cmake --build "$build_dir" -j"$jobs" "${targets[@]}"

export ASAN_OPTIONS="detect_leaks=1:detect_stack_use_after_return=1:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$source_dir/tests/sanitizers/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$source_dir/tests/sanitizers/ubsan.supp"

found_any=0
for h in "${harnesses[@]}"; do
  corpus="$out/corpus/$h"
  found="$out/found/$h"
  mkdir -p "$corpus" "$found"
  dict=()
  if [[ -f "$fuzz_dir/dict/$h.dict" ]]; then dict=(-dict="$fuzz_dir/dict/$h.dict"); fi
  before=$(find "$found" -type f | wc -l)
  echo "fuzz: $h for $seconds_each s (corpus $corpus, found inputs in $found)" >&2
  # One process: a found input stops this harness's run (fix it, then run again).
  "$build_dir/tests/fuzz/fuzz_$h" -max_total_time="$seconds_each" -timeout="$timeout" \
    -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$found/" "${dict[@]}" \
    "$corpus" "$fuzz_dir/corpus/$h" 2>"$out/$h.log" ||
    echo "fuzz: $h stopped on a found input (log: $out/$h.log)" >&2
  grep -E '^stat::number_of_executed_units|^stat::average_exec_per_sec|^Done|^==[0-9]+==ERROR|^SUMMARY' \
    "$out/$h.log" >&2 || true
  after=$(find "$found" -type f | wc -l)
  if ((after > before)); then
    found_any=1
    echo "fuzz: $h found $((after - before)) new input(s):" >&2
    ls -1 "$found" >&2
  fi
done
exit "$found_any"
