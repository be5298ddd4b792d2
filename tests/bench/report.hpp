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
  std::vector<SensitivityCost> sensitivity;  ///< runs with derivatives against plain runs (empty: not run)
  MachineInfo machine;
  double seconds = 0;           ///< wall time of the whole benchmark
  std::string command;          ///< the command line that generated it
};

/// Writes DIR/README.md, DIR/data/*.csv and DIR/figures/*.{png,svg}.
/// @throws std::runtime_error if a file cannot be written or gnuplot fails.
void WriteReport(const std::string& dir, const ReportInput& in);

}  // namespace tra::bench
