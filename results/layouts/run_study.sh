#!/usr/bin/env bash
# Regenerates the layout study in results/layouts/ (docs/layout.md): `slvs optimise` on the default
# scenario (points features) for N = 3, 4, 5, 6 lasers under each single objective and one weighted
# mix, then README.md (tables) from the report.json files.
#
#   results/layouts/run_study.sh [SLVS_BINARY]      (default: build/slvs; run from the repository root)
#
# Budgets (results/layouts/budgets.sh, shared with scripts/check_studies.sh; per run; every general
# run also solves the symmetric problem first, with the same budgets, and polishes its best layout
# and the regular N-gon):
#   conditioning, decoupling, noise   GN_ISRES, --starts 2 --global-evals 1500 --local-evals 1000
#                                     (the CLI defaults)
#   worst_tilt, mix                   GN_CRS2_LM (penalised), --starts 3 --global-evals 1000
#                                     --local-evals 800
#   convergence                       GN_ISRES, --starts 1 --global-evals 300 --local-evals 200
# mix = conditioning=1 + noise=0.05 + worst_tilt=0.05 (each term weighted by about 1 / its value on
# the nominal cross). Seed 1, plus seeds 2-5 (conditioning) and 2-3 (worst_tilt) for N = 4 to show
# the spread. No time limit, so the study is reproducible bit for bit.
set -euo pipefail
slvs=${1:-build/slvs}
here=results/layouts
scenario=scenarios/default.toml
[[ -x "$slvs" ]] || { echo "run_study.sh: $slvs not found (build first, run from the repository root)" >&2; exit 1; }
source "$here/budgets.sh"  # cheap, medium, costly; layout_run_args

start=$(date +%s)
for n in 3 4 5 6; do
  for objective in conditioning decoupling noise worst_tilt convergence mix; do
    layout_run_args "$objective"
    echo "N=$n $objective ..." >&2
    "$slvs" optimise --scenario "$scenario" --lasers "$n" "${terms[@]}" "${budget[@]}" \
      --seed 1 --quiet --out "$here/N${n}_${objective}" >/dev/null
  done
done
for seed in 2 3 4 5; do
  echo "N=4 conditioning seed $seed ..." >&2
  "$slvs" optimise --scenario "$scenario" --lasers 4 --objective conditioning "${cheap[@]}" \
    --seed "$seed" --quiet --no-plot --out "$here/seeds/N4_conditioning_seed$seed" >/dev/null
done
for seed in 2 3; do
  echo "N=4 worst_tilt seed $seed ..." >&2
  "$slvs" optimise --scenario "$scenario" --lasers 4 --objective worst_tilt "${medium[@]}" \
    --seed "$seed" --quiet --no-plot --out "$here/seeds/N4_worst_tilt_seed$seed" >/dev/null
done
end=$(date +%s)
/usr/bin/python3 "$here/make_table.py" "$here" "$((end - start))" >"$here/README.md"
echo "wrote $here/README.md ($((end - start)) s)" >&2
