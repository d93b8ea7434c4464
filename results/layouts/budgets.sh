# The optimiser budgets of the layout study, sourced by results/layouts/run_study.sh (which writes
# the study) and scripts/check_studies.sh (which re-runs it), so both run the same commands.
# Bash; defines the arrays cheap, medium, costly and the function layout_run_args.
cheap=(--starts 2 --global-evals 1500 --local-evals 1000)
medium=(--global crs --starts 3 --global-evals 1000 --local-evals 800)
costly=(--starts 1 --global-evals 300 --local-evals 200)

# layout_run_args OBJECTIVE: sets the arrays `budget` (the search options) and `terms` (the
# --objective options) of one objective of the study: conditioning, decoupling, noise,
# worst_tilt, convergence or mix (conditioning=1 + noise=0.05 + worst_tilt=0.05).
layout_run_args() {
  case $1 in
    conditioning|decoupling|noise) budget=("${cheap[@]}"); terms=(--objective "$1") ;;
    worst_tilt) budget=("${medium[@]}"); terms=(--objective worst_tilt) ;;
    convergence) budget=("${costly[@]}"); terms=(--objective convergence) ;;
    mix) budget=("${medium[@]}")
         terms=(--objective conditioning=1 --objective noise=0.05 --objective worst_tilt=0.05) ;;
    *) echo "budgets.sh: unknown objective '$1'" >&2; return 1 ;;
  esac
}
