#!/bin/sh
# Regenerates reports/optimisation: run from the repository root after the Release build
# of the README (cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j2):
#
#   sh reports/optimisation/regenerate.sh [TRA]      (TRA defaults to build/src/tra)
#
# The numbers are deterministic (common random numbers, seeded Sobol sets and NLopt); the wall
# times in the README are those of the machine that ran it.
set -eu
TRA=${1:-build/src/tra}
D=reports/optimisation
# Nominal designs (case 1 + case 2, 4 seeds), then the robust designs of both controllers
# (64 uncertain samples). Every command integrates by dopri5 (the default of tra optimize and
# tra pareto) and checks its result against CVODE (optimize.crosscheck). Each design is searched
# again with twice its evaluations (every stage's limit doubled) into NAME_double/: the report
# shows how far its J and gains move.
for design in aismc pid aismc_robust pid_robust; do
  "$TRA" optimize "$D/$design.ini" --out "$D/$design"
  starts=$(sed -n 's/^start_max_evals = //p' "$D/$design.ini")
  polish=$(sed -n 's/^polish_max_evals = //p' "$D/$design.ini")
  "$TRA" optimize "$D/$design.ini" --optimize.start_max_evals=$((2 * starts)) \
    --optimize.polish_max_evals=$((2 * polish)) --out "$D/${design}_double"
done

# Every gain set on two held-out Monte Carlo sets of the uncertainty set of studies/robustness.ini,
# 512 samples each in both cases of the paper (case 1's constant reference, case 2's cosine), with
# seeds no optimisation used: the selection set (mc.seed 7) picks the gains, the confirmation set
# (mc.seed 8: other samples and noise) states their improvement. Requirements (mc.fail_if) and
# loss of control (a sustained departure, docs/model.md section 11) are the study's own.
gain() { sed -n "s/^$2 = //p" "$1" | head -n 1; }
gains() {  # PID_DIR AISMC_DIR: the tuned gains of both controllers as command-line options
  echo "--controller.kP=$(gain "$1/best.ini" kP) --controller.kI=$(gain "$1/best.ini" kI)" \
       "--controller.kD=$(gain "$1/best.ini" kD) --controller.k1=$(gain "$2/best.ini" k1)" \
       "--controller.k2=$(gain "$2/best.ini" k2) --controller.C=$(gain "$2/best.ini" C)" \
       "--controller.Gamma=$(gain "$2/best.ini" Gamma)"
}
CASE2="--reference.type=cosine --reference.amplitude_deg=5 --reference.omega=1 --reference.offset_deg=0"
mc() {  # SET SEED NAME TITLE [GAINS...]: case 1 and case 2 of one gain set
  set_=$1 seed=$2 name=$3 title=$4
  shift 4
  for case in case1 case2; do
    extra=""
    [ "$case" = case2 ] && extra=$CASE2
    # shellcheck disable=SC2086
    "$TRA" montecarlo studies/robustness.ini --mc.runs=512 "--mc.seed=$seed" --mc.sampling=sobol \
      "--mc.title=$title" $extra "$@" --no-report --no-progress --out "$D/heldout/$set_/$name/$case"
  done
}
for pair in selection:7 confirmation:8; do
  set_=${pair%%:*} seed=${pair##*:}
  mc "$set_" "$seed" paper "paper's gains"
  # shellcheck disable=SC2046
  mc "$set_" "$seed" nominal "nominal-tuned gains" $(gains "$D/pid" "$D/aismc")
  # shellcheck disable=SC2046
  mc "$set_" "$seed" robust "robust gains" $(gains "$D/pid_robust" "$D/aismc_robust")
done
folders() {  # SET: the folders of every gain set, the paper's gains (the baseline) first
  out=""
  for name in paper nominal robust; do
    for case in case1 case2; do out="$out${out:+,}$D/heldout/$1/$name/$case"; done
  done
  echo "$out"
}

# The RMSE-TV(u) fronts (tracking against chattering) of the same scenario set, in tv/.
"$TRA" pareto "$D/pareto.ini" --pareto.trade=tv_u --out "$D/tv" --regenerate "sh $D/regenerate.sh"

# The first gain set of --heldout and --confirm (the paper's gains) is the baseline the others are
# compared with run by run.
designs=""
for design in aismc pid aismc_robust pid_robust; do designs="$designs${designs:+,}$D/$design,$D/${design}_double"; done
"$TRA" pareto "$D/pareto.ini" --out "$D" --optimized "$designs" \
  --heldout "$(folders selection)" --confirm "$(folders confirmation)" --regenerate "sh $D/regenerate.sh"
