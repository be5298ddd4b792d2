#!/usr/bin/env bash
# A fixed set of tra commands on small budgets, run into one folder: every output file, and each
# command's terminal output and exit code. Two builds are compared by running this with each and
# diffing the folders with tests/golden/compare.py (timings and paths are normalised there).
#
#   sh tests/golden/command_set.sh build/src/tra /tmp/golden-a
set -u
tra=$(realpath "$1")
out=$2
src=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$out" && mkdir -p "$out" && cd "$out" || exit 1
cp -r "$src/studies" studies
n=0
run() {  # run NAME ARGS...: terminal output and exit code of `tra ARGS...` into NAME.txt
  name=$1; shift
  n=$((n + 1))
  { "$tra" "$@"; echo "exit $?"; } > "$name.txt" 2>&1 < /dev/null
}
run help --help
for c in simulate reproduce optimize pareto montecarlo fit linearize worstcase; do run "help_$c" "$c" --help; done
run version --version
run simulate_case1 simulate studies/case1.ini --out simulate_case1
run simulate_case2_pid simulate studies/case2.ini --controller.type=pid --out simulate_case2_pid
run simulate_continuous simulate --controller.sample_time=0 --sensor.noise_std_deg=0 --out simulate_continuous
run simulate_dopri5 simulate studies/case1.ini --sim.method=dopri5 --actuator.tau=0.02 --controller.delay_samples=3 --out simulate_dopri5
run err_unknown_key simulate --controler.type=pid --out x
run err_bad_value simulate --controller.Gamma=-1 --out x
run err_two_studies simulate studies/case1.ini studies/case2.ini --out x
run err_unknown_command simulat
run reproduce reproduce --out reproduce
run linearize linearize studies/case1.ini --out linearize
run linearize_pid linearize studies/case1.ini --controller.type=pid --linearize.t_op=0 --no-figures --out linearize_pid
run linearize_report linearize studies/case1.ini --report linearize_report
run optimize_pid optimize --optimize.controller=pid --optimize.max_evals=40 --sim.t_end=2 --out optimize_pid
run optimize_eval optimize optimize_pid/optimize.ini --evaluate optimize_pid/best.ini
run optimize_aismc optimize --optimize.controller=aismc --optimize.algorithm=GN_DIRECT_L --optimize.max_evals=30 --sim.t_end=2 --out optimize_aismc
run optimize_interrupt optimize --optimize.controller=pid --optimize.max_evals=40 --sim.t_end=2 --interrupt-after 10 --out optimize_resume
run optimize_resume optimize --optimize.controller=pid --optimize.max_evals=40 --sim.t_end=2 --resume --out optimize_resume
run pareto pareto --pareto.points=3 --sim.t_end=2 --out pareto
run mc montecarlo studies/robustness.ini --mc.runs=64 --mc.threads=2 --sim.t_end=3 --out mc
run mc_interrupt montecarlo studies/robustness.ini --mc.runs=64 --mc.threads=1 --sim.t_end=3 --interrupt-after 20 --out mc_resume
run mc_resume montecarlo --resume mc_resume
run mc_replay montecarlo --replay mc --run 17 --out mc_replay
run mc_report montecarlo --report mc
run mc_sobol montecarlo studies/robustness.ini --mc.sensitivity=sobol --mc.runs=40 --sim.t_end=2 --out mc_sobol
run worstcase worstcase studies/robustness.ini --worstcase.global_evals=30 --worstcase.local_evals=10 --sim.t_end=2 --compare mc --out worstcase
run fit_truth simulate --controller.type=pid --mass.J_m=1.6 --sim.t_end=3 --out fit_truth
cut -d, -f1-5 fit_truth/trajectory.csv > fit_data.csv
run fit fit --fit.data=fit_data.csv --fit.params=mass.J_m --fit.lower.mass.J_m=0.5 --fit.upper.mass.J_m=3 --controller.type=pid --sim.t_end=3 --out fit
run fit_coverage fit --coverage 3 --sim.t_end=2 --out fit_coverage
echo "$n commands run into $out"
