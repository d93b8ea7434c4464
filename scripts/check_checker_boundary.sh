#!/usr/bin/env bash
# The independent checker's include boundary (checker/README.md): every #include <slvs/...> of a
# file under checker/ must be in the list below. Exits 1, naming the file and the include, when
# one is not; run by ctest as CheckerIncludeBoundary.
#
#   scripts/check_checker_boundary.sh [SOURCE_DIR]
set -euo pipefail
source_dir="${1:-$(cd "$(dirname "$0")/.." && pwd)}"
allowed='^slvs/(checker/[a-z0-9_]+|model/[a-z0-9_/]+|scenario/[a-z0-9_]+|servo/[a-z0-9_]+|verify/(interval_num_traits|interval_taylor|interval_taylor2|interval_servo_loop|interval_servo_models|polynomial_field))\.hpp$'
status=0
count=0
shopt -s nullglob
files=("$source_dir"/checker/*.hpp "$source_dir"/checker/*.cpp)
((${#files[@]})) || { echo "checker boundary: no files under $source_dir/checker" >&2; exit 1; }
for f in "${files[@]}"; do
  while IFS= read -r include; do
    count=$((count + 1))
    if ! [[ "$include" =~ $allowed ]]; then
      echo "checker boundary: ${f#"$source_dir"/} includes <$include>, outside the boundary" >&2
      status=1
    fi
  done < <(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*<\(slvs\/[^>]*\)>.*/\1/p' "$f")
  if grep -nE '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' "$f" | grep -v '"check_[a-z_]*\.hpp"\|"mpfi_interval\.hpp"' >&2; then
    echo "checker boundary: ${f#"$source_dir"/} has a quoted include outside checker/" >&2
    status=1
  fi
done
((status == 0)) && echo "checker boundary: ${#files[@]} files, $count slvs includes, all inside" >&2
exit $status
