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
# tra pareto) and checks its result against CVODE (optimize.crosscheck).
"$TRA" optimize "$D/aismc.ini" --out "$D/aismc"
"$TRA" optimize "$D/pid.ini" --out "$D/pid"
"$TRA" optimize "$D/aismc_robust.ini" --out "$D/aismc_robust"
"$TRA" optimize "$D/pid_robust.ini" --out "$D/pid_robust"

# Every gain set on one held-out Monte Carlo set: 512 samples of the uncertainty set of
# studies/robustness.ini with a seed no optimisation used; its requirements (mc.fail_if) and loss of
# control (a sustained departure, docs/model.md section 11) are the study's own.
gain() { sed -n "s/^$2 = //p" "$1" | head -n 1; }
gains() {  # PID_DIR AISMC_DIR: the tuned gains of both controllers as command-line options
  echo "--controller.kP=$(gain "$1/best.ini" kP) --controller.kI=$(gain "$1/best.ini" kI)" \
       "--controller.kD=$(gain "$1/best.ini" kD) --controller.k1=$(gain "$2/best.ini" k1)" \
       "--controller.k2=$(gain "$2/best.ini" k2) --controller.C=$(gain "$2/best.ini" C)" \
       "--controller.Gamma=$(gain "$2/best.ini" Gamma)"
}
mc() {  # TITLE OUT [GAINS...]
  title=$1 out=$2
  shift 2
  "$TRA" montecarlo studies/robustness.ini --mc.runs=512 --mc.seed=7 --mc.sampling=sobol \
    "--mc.title=$title" "$@" --out "$out"
}
mc "paper's gains" "$D/heldout/paper"
# shellcheck disable=SC2046
mc "nominal-tuned gains" "$D/heldout/nominal" $(gains "$D/pid" "$D/aismc")
# shellcheck disable=SC2046
mc "robust gains" "$D/heldout/robust" $(gains "$D/pid_robust" "$D/aismc_robust")

# The RMSE-TV(u) fronts (tracking against chattering) of the same scenario set, in tv/.
"$TRA" pareto "$D/pareto.ini" --pareto.trade=tv_u --out "$D/tv" --regenerate "sh $D/regenerate.sh"

# The first --heldout folder (the paper's gains) is the baseline the others are compared with run by run.
"$TRA" pareto "$D/pareto.ini" --out "$D" --optimized "$D/aismc,$D/pid,$D/aismc_robust,$D/pid_robust" \
  --heldout "$D/heldout/paper,$D/heldout/nominal,$D/heldout/robust" --regenerate "sh $D/regenerate.sh"
