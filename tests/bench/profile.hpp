// Where the instructions of one simulation go: this program runs itself
// under `valgrind --tool=callgrind` (instruction counts do not depend on
// the load of the machine), with collection limited to the simulation calls
// after a warm-up, and splits the count into the parts of the CVODE path
// (the other methods, tra dopri5 among them, get their total only).
// Also: the memory of a metrics-only run (heap calls, peak heap, peak RSS)
// in a fresh process, and the throughput of runs on 1 and 2 threads.
#pragma once

#include <string>
#include <vector>

#include "bench/methods.hpp"

namespace tra::bench {

struct ProfileConfig {
  int case_number = 1;
  bool continuous = false;
  MethodSpec method{Family::kCvodeAdamsExact, 1e-4};
};

struct ProfileResult {
  ProfileConfig config;
  bool ok = false;
  std::string message;  ///< why not, when !ok
  int runs = 0;
  RunOutput work;       ///< counters of one run
  double total = 0;     ///< Ir per simulation (the simulation call, after warm-up)
  // A partition of `total` (CVODE configurations only; Ir per simulation):
  double rhs = 0;           ///< the right-hand side function (with its sin/cos)
  double roots = 0;         ///< the root functions
  double interpolation = 0; ///< CVodeGetDky: grid rows (continuous), stop-time value (sampled)
  double reinit = 0;        ///< CVodeReInit calls
  double cvode_step = 0;    ///< the rest of CVode(): step, error test, order/step choice, root finding logic
  double cvode_other = 0;   ///< other SUNDIALS calls of the simulator (stop time, root info, statistics, set-up)
  double simulator = 0;     ///< the simulator's own loop: controller, noise, rows, metrics, validation
  // Not part of the partition:
  double nvector = 0;       ///< self cost of all vector operations: SUNDIALS' generic N_V* functions and
                            ///< the compiled kernels of src/sim/cvode/serial_ops (inside cvode_step and interpolation)
  double nvector_kernels = 0;  ///< of which the compiled kernels of src/sim/cvode/serial_ops
  double pow_calls = 0;     ///< libm pow (step-size selection in CVODE)
  /// Inclusive Ir per simulation of named (exported) SUNDIALS functions and
  /// of the simulator's error-weight function; they overlap (a dispatcher
  /// includes its kernel).
  std::vector<std::pair<std::string, double>> parts;
};

/// The configurations the report profiles.
std::vector<ProfileConfig> ProfileConfigs(bool quick);

/// Runs one configuration under callgrind (`runs` simulations after a warm-up).
ProfileResult RunProfile(const ProfileConfig& config, int runs, const std::string& work_dir);

/// The child side: `--profile-child CASE MODE FAMILY SETTING RUNS`.
int ProfileChild(int argc, char** argv);

struct MemoryResult {
  bool continuous = false;
  double t_end = 0;
  bool ok = false;
  std::string message;
  long heap_calls = -1;     ///< allocations during one metrics-only run after a warm-up run
  long heap_peak = -1;      ///< peak heap bytes above the level before that run
  long heap_retained = -1;  ///< heap bytes still held after it (by the Simulator, for the next run)
  long rss_kb = 0;          ///< peak RSS of the whole (fresh) process
  long steps = 0;
  long events = 0;          ///< mass events of the run
};
/// Case 1, metrics only (no observer, noise generated inside), in a fresh process.
MemoryResult MeasureMemory(bool continuous, double t_end);
/// The child side: `--memory-child MODE T_END`.
int MemoryChild(int argc, char** argv);

struct ThroughputResult {
  int threads = 0;
  long runs = 0;
  double seconds = 0;      ///< wall
  double cpu_seconds = 0;  ///< user + system time of the process (all threads) over the same interval
  double runs_per_second() const { return seconds > 0 ? runs / seconds : 0; }
  double runs_per_cpu_second() const { return cpu_seconds > 0 ? runs / cpu_seconds : 0; }
};
/// One invocation of the `tra montecarlo` command, statistics only
/// (`--no-report --no-progress --out DIR`), every setting not named here at
/// its default.
struct MonteCarloCommand {
  std::string study;        ///< the study file's path; empty: the built-in study
  std::string study_shown;  ///< the study file as the report names it (e.g. studies/case1.ini)
  std::string method;       ///< passed as `--sim.method=METHOD` unless empty (the default method)
  int threads = 1;          ///< --mc.threads
  long runs = 0;            ///< --mc.runs (each run with every default controller)
  std::string lanes;        ///< passed as `--sim.lanes=LANES` unless empty (auto, the default)
  std::vector<std::string> extra;  ///< further options
  /// "montecarlo", or "optimize" (the study file run as it is: no --mc.runs or --mc.threads, no figures)
  std::string subcommand = "montecarlo";
};
/// The command's wall and CPU time, when it was built.
struct CommandThroughput {
  bool ok = false;
  std::string message;  ///< why not, when !ok
  std::string command;  ///< as the report shows it (`tra montecarlo ... --out DIR`)
  std::string study;    ///< MonteCarloCommand::study_shown
  std::string method;   ///< the sim.method given on the command line; empty: the default
  int threads = 0;
  long runs = 0;
  std::string lanes;       ///< MonteCarloCommand::lanes
  double seconds = 0;      ///< wall time of the process [s]
  double cpu_seconds = 0;  ///< user + system time of the process, all threads [s]
};
/// Runs the command as a separate process in a temporary folder (removed after).
/// @param tra the path of the tra executable.
CommandThroughput MeasureMonteCarloCommand(const std::string& tra, const MonteCarloCommand& command);

/// Case 1 sampled, metrics only, `runs` runs with seeds 1..runs on `threads`
/// threads (tra::ParallelFor, one Simulator per worker).
ThroughputResult MeasureThroughput(int threads, long runs, double t_end);

}  // namespace tra::bench
