#!/bin/sh
# Regenerates reports/robustness from the repository root (after a build):
# the Monte Carlo study, the Sobol study (the same study with the Saltelli
# design: N = 1024 base samples x (8 inputs + 2) = 10,240 runs per
# controller) and the same at twice N (N = 2048, 20,480 runs per controller,
# into sobol/double), the worst case compared with the Monte Carlo samples,
# the same search at about twice its evaluation budget (into
# worstcase/double: every phase with a budget doubled; the 256 vertices are
# all evaluated already), then the report, which reads all of them and says
# whether the Sobol ranking and the worst case hold at twice the budget.
# sobol/double/runs.csv (16 MB) is not committed: the report reads only that
# study's summary.json.
set -e
TRA=${TRA:-build/src/tra}
OUT=reports/robustness
"$TRA" montecarlo studies/robustness.ini --out "$OUT" --no-report --no-progress
"$TRA" montecarlo studies/robustness.ini --mc.sensitivity=sobol --mc.runs=10240 --out "$OUT/sobol" --no-report --no-progress
"$TRA" montecarlo studies/robustness.ini --mc.sensitivity=sobol --mc.runs=20480 --out "$OUT/sobol/double" --no-report --no-progress
"$TRA" worstcase studies/robustness.ini --compare "$OUT" --out "$OUT/worstcase"
"$TRA" worstcase studies/robustness.ini --worstcase.design_points=1024 --worstcase.global_evals=2000 \
  --worstcase.local_evals=400 --worstcase.check_points=1024 --no-progress --out "$OUT/worstcase/double"
"$TRA" montecarlo --report "$OUT"
