#!/usr/bin/env bash
# MPI speed-up of `slvs basin`: the same fixed grid under `mpirun -np 1` and `mpirun -np 2`, one
# OpenMP thread per rank, in the same run; prints both times, rates and their ratio, and checks
# that the two basin.csv are identical.
#
#   bench/run_mpi_speedup.sh [BUILD_DIR [N [REPEATS]]]
#
# BUILD_DIR defaults to <repo>/build; the grid is tilt_x, tilt_y over -70..70 deg in N steps
# each (default N = 25, i.e. 625 starts) on the default scenario (planar plant); each
# configuration runs REPEATS times (default 3) and the fastest run counts. Needs mpirun
# (openmpi-bin) and an slvs built with MPI. Exit status 0, or 1 on a failure or a mismatch.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
build_dir="${1:-$root/build}"
n="${2:-25}"
repeats="${3:-3}"
slvs="$build_dir/slvs"
if [[ ! -x "$slvs" ]]; then
  echo "run_mpi_speedup.sh: $slvs not found; build first: cmake --build $build_dir -j2" >&2
  exit 1
fi
if ! command -v mpirun >/dev/null 2>&1; then
  echo "run_mpi_speedup.sh: mpirun not found (apt-get install openmpi-bin libopenmpi-dev)" >&2
  exit 1
fi
mpi=(mpirun --oversubscribe)
if [[ $(id -u) -eq 0 ]]; then mpi+=(--allow-run-as-root); fi

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
args=(basin --scenario "$root/scenarios/default.toml" --grid "tilt_x=-70:70:$n"
      --grid "tilt_y=-70:70:$n" --threads 1 --no-plot --quiet)
points=$((n * n))

best() {  # best wall time (s) of `mpirun -np $1 slvs basin ...` over the repeats
  local np=$1 t best_t=""
  for ((r = 0; r < repeats; r++)); do
    local start end
    start=$(date +%s.%N)
    OMP_NUM_THREADS=1 "${mpi[@]}" -np "$np" "$slvs" "${args[@]}" --out "$work/np$np" >/dev/null
    end=$(date +%s.%N)
    t=$(echo "$end - $start" | bc -l)
    if [[ -z "$best_t" ]] || (($(echo "$t < $best_t" | bc -l))); then best_t=$t; fi
  done
  echo "$best_t"
}

t1=$(best 1)
t2=$(best 2)
if ! cmp -s "$work/np1/basin.csv" "$work/np2/basin.csv"; then
  echo "run_mpi_speedup.sh: basin.csv differs between 1 and 2 ranks" >&2
  exit 1
fi
printf 'slvs basin, default scenario, %d starts (%dx%d over +-70 deg), planar plant, 1 thread/rank\n' \
  "$points" "$n" "$n"
printf 'host: %s, %s CPUs\n' "$(hostname)" "$(nproc)"
printf '  mpirun -np 1: %8.3f s  %8.1f points/s\n' "$t1" "$(echo "$points / $t1" | bc -l)"
printf '  mpirun -np 2: %8.3f s  %8.1f points/s\n' "$t2" "$(echo "$points / $t2" | bc -l)"
printf '  speed-up (np 2 / np 1): %.2f\n' "$(echo "$t1 / $t2" | bc -l)"
