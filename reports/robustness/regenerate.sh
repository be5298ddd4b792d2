#!/bin/sh
# Regenerates reports/robustness from the repository root (after a build):
# the Monte Carlo study, the Sobol study (the same study with the Saltelli
# design: N = 1024 base samples x (8 inputs + 2) = 10,240 runs per
# controller), the worst case compared with the Monte Carlo samples, then
# the report, which reads all three.
set -e
TRA=${TRA:-build/src/tra}
OUT=reports/robustness
"$TRA" montecarlo studies/robustness.ini --out "$OUT" --no-report --no-progress
"$TRA" montecarlo studies/robustness.ini --mc.sensitivity=sobol --mc.runs=10240 --out "$OUT/sobol" --no-report --no-progress
"$TRA" worstcase studies/robustness.ini --compare "$OUT" --out "$OUT/worstcase"
"$TRA" montecarlo --report "$OUT"
