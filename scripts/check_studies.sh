#!/usr/bin/env bash
# Re-runs the quick studies of results/ (the commands of results/README.md and of each study's
# run script) into a temporary directory and compares their numbers with the committed files.
#
#   scripts/check_studies.sh [--quick] [BUILD_DIR]      (BUILD_DIR defaults to <repo>/build)
#
# Exit 0 when every number matches, 1 with one line per drifted file ("FILE: first difference"),
# 2 on bad usage. Nothing under results/ is written. Progress on stderr.
#
# Studies re-run with --quick (about 3 minutes on the shared 2-core machine; the ctest
# CheckQuickStudies):
#   demo/                              slvs demo
#   robustness/misalignment-<set>/     the sweeps of results/robustness/run.sh (points, decoupled,
#   robustness/calibration-<set>/      robust), a few seconds each
#   robustness/curvature-concave_cylinder/
#   layouts/N<n>_{conditioning,decoupling,noise}/, layouts/seeds/N4_conditioning_seed<k>/
#                                      the cheap budgets of results/layouts/run_study.sh
# Without --quick (about 10 minutes), also:
#   validate/                          slvs validate --frames 2 (501 rendered frames)
#   layouts/N<n>_{worst_tilt,convergence,mix}/, layouts/seeds/N4_worst_tilt_seed<k>/
# Not re-run: robustness basins (about 12 minutes), certify/ (about 30 minutes; its verdicts are
# re-checked by results/certify/run.sh itself), bench/ (timings, machine-dependent by nature).
#
# Comparison. CSV: the same header and rows; JSON: the same structure. Text cells compare
# exactly. Numbers compare EXACTLY (the double printed with 17 significant digits): every study
# is deterministic for a given build and seed whatever the thread count (results/README.md), so
# any difference is a drift of the code or of the committed file. Not compared: wall-clock
# fields (JSON keys timing, seconds, seconds_to_best, evaluations_per_second: they measure the
# machine), scenario_file (the path the study was run from), files (the list of outputs: the
# re-run writes no PNG, --no-plot), images and Markdown tables. A committed CSV, JSON or TOML
# file that the re-run does not write is a drift.
set -euo pipefail

quick=0
if [[ ${1:-} == --quick ]]; then quick=1; shift; fi
if [[ $# -gt 1 || ${1:-} == -* ]]; then
  echo "usage: scripts/check_studies.sh [--quick] [BUILD_DIR]" >&2
  exit 2
fi
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${1:-$root/build}"
slvs="$build_dir/slvs"
[[ -x "$slvs" ]] || { echo "check_studies.sh: $slvs not found; build first" >&2; exit 2; }
command -v python3 >/dev/null || { echo "check_studies.sh: python3 is needed" >&2; exit 2; }

work="$(mktemp -d "${TMPDIR:-/tmp}/slvs-check-studies.XXXXXX")"
trap 'rm -rf "$work"' EXIT
cd "$root"  # the studies' commands are written from the repository root

pairs=()  # "committed_dir fresh_dir" pairs to compare
run() {   # run NAME COMMAND...: runs the command (its --out points into $work)
  local name=$1; shift
  echo "== $name" >&2
  if ! "$@" >"$work/$(echo "$name" | tr / _).log" 2>&1; then
    echo "$name: the command failed: $*" >&2
    tail -5 "$work/$(echo "$name" | tr / _).log" >&2
    exit 1
  fi
}

# demo
run demo "$slvs" demo --out "$work/demo"
pairs+=("results/demo $work/demo")

# robustness sweeps (results/robustness/run.sh)
scenario=scenarios/default.toml
for set in points decoupled robust; do
  run "misalignment-$set" "$slvs" sweep --scenario "$scenario" --set "task.features=\"$set\"" \
    --set 'task.desired="model"' --param 'errors.sensor_rotation_deg[1]=0:5:11' \
    --param 'errors.sensor_translation[0]=0:0.02:11' --no-plot --out "$work/misalignment-$set"
  pairs+=("results/robustness/misalignment-$set $work/misalignment-$set")
  run "calibration-$set" "$slvs" sweep --scenario "$scenario" --set "task.features=\"$set\"" \
    --set 'task.desired="model"' --param 'errors.fx_scale+errors.fy_scale=0.7:1.3:13' \
    --param 'errors.u0_offset=0:40:9' --no-plot --out "$work/calibration-$set"
  pairs+=("results/robustness/calibration-$set $work/calibration-$set")
done
run curvature "$slvs" sweep --scenario scenarios/concave_cylinder.toml \
  --param 'task.desired_depth=0.2:0.9:15' --no-plot --out "$work/curvature-concave_cylinder"
pairs+=("results/robustness/curvature-concave_cylinder $work/curvature-concave_cylinder")

# layouts (results/layouts/run_study.sh: the same seeds, and its budgets from budgets.sh)
source "$root/results/layouts/budgets.sh"  # cheap, medium, costly; layout_run_args
objectives=(conditioning decoupling noise)
((quick)) || objectives+=(worst_tilt convergence mix)
for n in 3 4 5 6; do
  for objective in "${objectives[@]}"; do
    layout_run_args "$objective"
    run "layout N$n $objective" "$slvs" optimise --scenario "$scenario" --lasers "$n" \
      "${terms[@]}" "${budget[@]}" --seed 1 --quiet --no-plot --out "$work/N${n}_${objective}"
    pairs+=("results/layouts/N${n}_${objective} $work/N${n}_${objective}")
  done
done
for seed in 2 3 4 5; do
  run "layout N4 conditioning seed $seed" "$slvs" optimise --scenario "$scenario" --lasers 4 \
    --objective conditioning "${cheap[@]}" --seed "$seed" --quiet --no-plot \
    --out "$work/N4_conditioning_seed$seed"
  pairs+=("results/layouts/seeds/N4_conditioning_seed$seed $work/N4_conditioning_seed$seed")
done
if ((!quick)); then
  for seed in 2 3; do
    run "layout N4 worst_tilt seed $seed" "$slvs" optimise --scenario "$scenario" --lasers 4 \
      --objective worst_tilt "${medium[@]}" --seed "$seed" --quiet --no-plot \
      --out "$work/N4_worst_tilt_seed$seed"
    pairs+=("results/layouts/seeds/N4_worst_tilt_seed$seed $work/N4_worst_tilt_seed$seed")
  done
  run validate "$slvs" validate --scenario scenarios/default.toml --out "$work/validate" --frames 2
  pairs+=("results/validate $work/validate")
fi

echo "== comparing ${#pairs[@]} studies" >&2
printf '%s\n' "${pairs[@]}" | python3 -c '
import csv, json, math, os, sys

SKIP_KEYS = {"timing", "seconds", "seconds_to_best", "evaluations_per_second", "scenario_file",
             "files"}

def number(text):
    try:
        return float(text)
    except ValueError:
        return None

def same_cell(a, b):
    x, y = number(a), number(b)
    if x is None or y is None:
        return a == b
    return x == y or (math.isnan(x) and math.isnan(y))

def compare_csv(old, new):
    with open(old, newline="") as f:
        a = list(csv.reader(f))
    with open(new, newline="") as f:
        b = list(csv.reader(f))
    if a[:1] != b[:1]:
        return "header differs"
    if len(a) != len(b):
        return "%d rows committed, %d now" % (len(a) - 1, len(b) - 1)
    header = a[0]
    for i, (ra, rb) in enumerate(zip(a[1:], b[1:]), start=1):
        for j, (x, y) in enumerate(zip(ra, rb)):
            if not same_cell(x, y):
                column = header[j] if j < len(header) else str(j)
                return "row %d, column %s: committed %s, now %s" % (i, column, x, y)
        if len(ra) != len(rb):
            return "row %d: %d cells committed, %d now" % (i, len(ra), len(rb))
    return None

def compare_json(a, b, path):
    if isinstance(a, dict) and isinstance(b, dict):
        keys = [k for k in a if k not in SKIP_KEYS]
        if set(keys) != set(k for k in b if k not in SKIP_KEYS):
            return "%s: keys differ" % (path or "top level")
        for k in keys:
            d = compare_json(a[k], b[k], path + "." + k)
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return "%s: %d entries committed, %d now" % (path, len(a), len(b))
        for i, (x, y) in enumerate(zip(a, b)):
            d = compare_json(x, y, "%s[%d]" % (path, i))
            if d:
                return d
        return None
    numeric = lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)
    if numeric(a) and numeric(b):
        return None if float(a) == float(b) else "%s: committed %r, now %r" % (path, a, b)
    return None if a == b else "%s: committed %r, now %r" % (path, a, b)

drifted = 0
files = 0
for line in sys.stdin:
    old_dir, new_dir = line.split()
    names = sorted(n for n in os.listdir(old_dir) if n.endswith((".csv", ".json", ".toml")))
    for name in names:
        old, new = os.path.join(old_dir, name), os.path.join(new_dir, name)
        files += 1
        if not os.path.exists(new):
            diff = "not written by the re-run"
        elif name.endswith(".csv"):
            diff = compare_csv(old, new)
        elif name.endswith(".json"):
            diff = compare_json(json.load(open(old)), json.load(open(new)), "")
        else:  # scenario.toml, layout.toml: the effective input, text
            diff = None if open(old).read() == open(new).read() else "text differs"
        if diff:
            drifted += 1
            print("%s: %s" % (old, diff))
print("check_studies: %d files compared, %d drifted" % (files, drifted), file=sys.stderr)
sys.exit(1 if drifted else 0)
'
