#!/usr/bin/env bash
# Runs the benchmark programs of an existing build (it builds nothing) and writes the JSON results
# and a Markdown report (docs/bench.md).
#
#   bench/run_benchmarks.sh [BUILD_DIR [OUTPUT_DIR]] [-- extra Google Benchmark flags]
#
# BUILD_DIR defaults to <repo>/build, OUTPUT_DIR to <repo>/results/bench. Writes
# OUTPUT_DIR/bench_{features,control,trajectory}.json (and bench_{detect,basin,layout,certify,coded}.json
# when those programs are built) and OUTPUT_DIR/report.md, and prints the
# report. Extra flags after "--" go to every program (e.g. --benchmark_repetitions=5; the report
# then uses the medians). Exit status: 0, or 1 if a program or a benchmark failed.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
build_dir="$root/build"
out_dir="$root/results/bench"
if [[ $# -gt 0 && "$1" != "--" ]]; then build_dir="$1"; shift; fi
if [[ $# -gt 0 && "$1" != "--" ]]; then out_dir="$1"; shift; fi
if [[ $# -gt 0 && "$1" == "--" ]]; then shift; fi
extra=("$@")

python=/usr/bin/python3
programs=(bench_features bench_control bench_trajectory)
# Reported generically when built (report.py EXTRA_PROGRAMS).
for p in bench_detect bench_basin bench_layout bench_certify bench_coded; do
  if [[ -x "$build_dir/bench/$p" ]]; then programs+=("$p"); fi
done
for p in "${programs[@]:0:3}"; do
  if [[ ! -x "$build_dir/bench/$p" ]]; then
    echo "run_benchmarks.sh: $build_dir/bench/$p not found; build first:" >&2
    echo "  cmake --build $build_dir -j2" >&2
    exit 1
  fi
done
mkdir -p "$out_dir"

status=0
for p in "${programs[@]}"; do
  echo "running $p ..." >&2
  # Google Benchmark 1.7: --benchmark_min_time is a number of seconds (no "s" suffix).
  if ! "$build_dir/bench/$p" --benchmark_format=json --benchmark_min_time=0.2 \
      ${extra[@]+"${extra[@]}"} >"$out_dir/$p.json.tmp"; then
    echo "run_benchmarks.sh: $p failed" >&2
    status=1
  fi
  mv "$out_dir/$p.json.tmp" "$out_dir/$p.json"
done

"$python" "$here/report.py" "$out_dir" --output "$out_dir/report.md" || status=1
exit "$status"
