#!/usr/bin/env bash
# Builds slvs with AddressSanitizer + UndefinedBehaviorSanitizer (LeakSanitizer included) in its
# own build directory and runs the fast tests under ctest. Exits non-zero when a test fails or
# when any sanitizer wrote a report (reports go to files, so a report from a child process, e.g.
# the slvs CLI a test runs and whose exit code it checks, is not lost). See docs/testing.md.
#
#   scripts/sanitize.sh [ctest arguments...]     e.g. scripts/sanitize.sh -R Scenario
#
# Environment:
#   BUILD_DIR   build directory (default build-asan, next to the sources)
#   CXX         compiler (default clang++ when installed, else g++). With clang++ the tree is
#               configured with SLVS_BUILD_FUZZ=ON too, so scripts/fuzz.sh reuses the same build
#   JOBS        parallel build jobs (default 2)
#   TARGETS     build only these targets (space separated, e.g. "test_fuzz_regressions"; default
#               all); pair it with a ctest -R selecting their tests
#   SLOW_TESTS  ctest regex of the tests left out as slow (default below; "" runs everything)
set -euo pipefail
source_dir="$(cd "$(dirname "$0")/.." && pwd)"
build_dir="${BUILD_DIR:-$source_dir/build-asan}"
jobs="${JOBS:-2}"
if [[ -z "${CXX:-}" ]]; then
  if command -v clang++ >/dev/null; then CXX=clang++; else CXX=g++; fi
fi
# The slow tests: each took more than 10 s in one normal Release run (g++, 2 shared cores; the
# timings are in docs/testing.md), so minutes under the sanitizers: certification runs, the
# detection statistics and the quick studies (CheckQuickStudies: 52-59 s in Release, past
# ctest's 600 s timeout under ASan); and the install test, which builds a separate, unsanitized
# project against the install tree.
default_slow='^(CertifyServo\.DecoupledTaughtUnderCalibrationErrors|CertifyCli\.WideParameterBoxCertificatesPassTheChecker|CertifyServo\.SoundnessFullPoseSimulationsFromTheCertifiedSet|Detect\.RmsErrorOver1000RandomFramesAtNoise2|CertifyServo\.LadderReachesTheFalsificationBound|CheckQuickStudies|InstallAndFindPackage)$'
slow_tests="${SLOW_TESTS-$default_slow}"

options=(-DSLVS_SANITIZE=ON -DSLVS_BUILD_BENCH=OFF)
if [[ "$("$CXX" --version)" == *clang* ]]; then options+=(-DSLVS_BUILD_FUZZ=ON); fi
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

echo "sanitize: configuring $build_dir with $CXX" >&2
mkdir -p "$build_dir"
cmake -S "$source_dir" -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER="$CXX" "${launcher[@]}" "${options[@]}" >"$build_dir/sanitize-configure.log" 2>&1 ||
  { cat "$build_dir/sanitize-configure.log" >&2; exit 1; }
# Reports are written to files under one fresh folder; the runs stop at the first report. Set
# before the build: gtest_discover_tests runs each test program then.
reports="$build_dir/sanitizer-reports"
rm -rf "$reports"
mkdir -p "$reports"
supp="$source_dir/tests/sanitizers"
export ASAN_OPTIONS="log_path=$reports/report:detect_leaks=1:halt_on_error=1:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="log_path=$reports/report:print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp"

print_reports() {
  shopt -s nullglob
  local report_files=("$reports"/*)
  if ((${#report_files[@]})); then
    echo "sanitize: ${#report_files[@]} sanitizer report(s):" >&2
    for f in "${report_files[@]}"; do
      echo "==== $f" >&2
      cat "$f" >&2
    done
    return 1
  fi
  echo "sanitize: no sanitizer report" >&2
}

echo "sanitize: building (-j$jobs)" >&2
targets=()
for t in ${TARGETS:-}; do targets+=(--target "$t"); done
if ! cmake --build "$build_dir" -j"$jobs" "${targets[@]}"; then
  print_reports || true
  exit 1
fi

# The MPI tests run slvs under mpirun: OpenMPI leaks by design at exit, mostly from its plugins,
# which it unloads first, so LeakSanitizer shows them as "<unknown module>" and no suppression
# can name them. Those tests run in a second pass with ASan and UBSan but without leak checks.
mpi_tests='^MpiTest\.'
status=0
ctest_args=(--test-dir "$build_dir" --output-on-failure -j"$jobs")
echo "sanitize: ctest ${ctest_args[*]} -E <slow|MPI> $*" >&2
ctest "${ctest_args[@]}" -E "${slow_tests:+$slow_tests|}$mpi_tests" "$@" || status=1
echo "sanitize: ctest ${ctest_args[*]} -R '$mpi_tests' (no leak checks) $*" >&2
ASAN_OPTIONS="${ASAN_OPTIONS/detect_leaks=1/detect_leaks=0}" \
  ctest "${ctest_args[@]}" -R "$mpi_tests" ${slow_tests:+-E "$slow_tests"} "$@" || status=1

print_reports || status=1
exit "$status"
