#!/bin/sh
# Regenerates reports/optimisation: run from the repository root after the Release build
# of the README (cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j2):
#
#   sh reports/optimisation/regenerate.sh [TRA]      (TRA defaults to build/src/tra)
#
# About 10 minutes on 2 cores. The numbers are deterministic (common random numbers, seeded
# NLopt); the wall times in the README are those of the machine that ran it.
set -eu
TRA=${1:-build/src/tra}
D=reports/optimisation
"$TRA" optimize "$D/aismc.ini" --out "$D/aismc"
"$TRA" optimize "$D/pid.ini" --out "$D/pid"
"$TRA" pareto "$D/pareto.ini" --out "$D" --optimized "$D/aismc,$D/pid" --regenerate "sh $D/regenerate.sh"
