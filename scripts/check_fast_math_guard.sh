#!/usr/bin/env bash
# Every interval header must refuse -ffast-math (docs/certify.md 7.2, "Rounding"): each one is
# compiled (syntax only) with -ffast-math and must fail with the guard's message, then without it
# and must compile. Exit 1 naming the header otherwise. Run by ctest as IntervalHeadersRefuseFastMath.
#
#   scripts/check_fast_math_guard.sh BUILD_DIR [CXX]
set -euo pipefail
build_dir="$1"
cxx="${2:-c++}"
headers=(verify/interval.hpp verify/interval_fast.hpp verify/interval_taylor.hpp
         verify/interval_taylor2.hpp checker/mpfi_interval.hpp)
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
status=0
for h in "${headers[@]}"; do
  echo "#include <slvs/$h>" > "$tmp/t.cpp"
  flags=(-std=c++20 -fsyntax-only -I "$build_dir/include" -isystem /usr/include/eigen3)
  if "$cxx" "${flags[@]}" -ffast-math "$tmp/t.cpp" > "$tmp/out" 2>&1; then
    echo "fast-math guard: $h compiles with -ffast-math" >&2
    status=1
  elif ! grep -q "needs IEEE semantics and directed rounding" "$tmp/out"; then
    echo "fast-math guard: $h fails with -ffast-math, but not on the guard:" >&2
    head -5 "$tmp/out" >&2
    status=1
  fi
  if ! "$cxx" "${flags[@]}" "$tmp/t.cpp" > "$tmp/out" 2>&1; then
    echo "fast-math guard: $h does not compile without -ffast-math:" >&2
    head -5 "$tmp/out" >&2
    status=1
  fi
done
((status == 0)) && echo "fast-math guard: ${#headers[@]} interval headers refuse -ffast-math" >&2
exit $status
