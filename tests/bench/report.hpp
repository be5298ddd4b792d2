// reports/performance: README.md (tables, targets, machine), the
// work-precision figures (gnuplot, PNG and SVG) and the data as CSV.
#pragma once

#include <string>
#include <vector>

#include "bench/profile.hpp"
#include "bench/sensitivity.hpp"
#include "bench/sweep.hpp"
#include "bench/tolerance.hpp"

namespace tra::bench {

struct MachineInfo {
  std::string cpu;        ///< model name from /proc/cpuinfo
  int logical_cpus = 0;
  std::string mhz;        ///< as reported at the start
  std::string cache;
  std::string kernel;     ///< uname -srm
  std::string loadavg_start, loadavg_end;
  std::string compiler, flags, build_type;
  std::string sundials, boost;
  std::string date;       ///< UTC
};
MachineInfo CollectMachineInfo();

struct ReportInput {
  SweepOptions sweep;
  std::vector<ScenarioResult> results;
  ToleranceSweep tolerance;     ///< the default tolerances from the accuracy suite (empty: not run)
  std::vector<ProfileResult> profiles;
  std::vector<MemoryResult> memory;
  std::vector<ThroughputResult> throughput;
  std::string montecarlo_note;  ///< said when the command could not be measured
  /// The `tra montecarlo` command on studies/case1.ini at 1 and 2 threads: at
  /// its defaults (the 1-thread run is the per-simulation target's) and with
  /// --sim.method=adams.
  std::vector<CommandThroughput> montecarlo;
  CommandThroughput montecarlo_large;  ///< the 10,000 samples at the defaults on 2 threads (!ok: not run)
  // One run at a time (--sim.lanes=1) against the lanes of the default, and the ensembles of the lanes' targets.
  CommandThroughput montecarlo_scalar;        ///< the 1-thread target run with --sim.lanes=1
  CommandThroughput montecarlo_large_scalar;  ///< the 10,000 samples with --sim.lanes=1
  CommandThroughput sobol, sobol_scalar;      ///< the Sobol study of reports/robustness, 2 threads
  CommandThroughput robust, robust_scalar;    ///< the robust design reports/optimisation/aismc_robust.ini
  int lanes = 1;          ///< what sim.lanes=auto chose on this machine
  std::string lanes_isa;  ///< its kernel's instruction set
  std::vector<SensitivityCost> sensitivity;  ///< runs with derivatives against plain runs (empty: not run)
  MachineInfo machine;
  double seconds = 0;           ///< wall time of the whole benchmark
  std::string command;          ///< the command line that generated it
};

/// Writes DIR/README.md, DIR/data/*.csv and DIR/figures/*.{png,svg}.
/// @throws std::runtime_error if a file cannot be written or gnuplot fails.
void WriteReport(const std::string& dir, const ReportInput& in);

}  // namespace tra::bench
