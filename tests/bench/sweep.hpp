// The work-precision sweep: every method at every setting on every
// scenario, its error against the reference, and its median time over
// repeats taken in interleaved rounds after a warm-up.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "bench/measure.hpp"
#include "bench/methods.hpp"

namespace tra::bench {

struct SweepOptions {
  bool quick = false;       ///< a few settings, a short t_end, few repeats (smoke test)
  double t_end = 10.0;      ///< simulated time of every scenario [s]
  double min_time = 0.6;    ///< timed seconds per point, at least (over all rounds)
  int min_runs = 15;        ///< timed runs per point, at least
  int max_runs = 2000;      ///< timed runs per point, at most
  int rounds = 3;           ///< the timed runs of a point are spread over this many rounds
  int ref_substeps = 40;    ///< DOP853 steps per grid interval of the reference
  int ref_check_substeps = 80;  ///< ... of the second reference
  double ref_cvode_rtol = 1e-13;  ///< CVODE BDF at this rtol (atol = rtol * 1e-2): the third
  bool verbose = true;      ///< progress on stderr
};

/// One method at one setting on one scenario.
struct Point {
  MethodSpec method;
  RunOutput work;  ///< counters of the untimed run (phi dropped after use)
  double error = std::numeric_limits<double>::quiet_NaN();  ///< max_k |phi_k - phi_ref_k| [rad]
  std::vector<double> wall, cpu;  ///< per timed run [s]
  Summary wall_s, cpu_s;
};

struct ScenarioResult {
  Scenario scenario;
  std::vector<double> ref_phi;  ///< DOP853, ref_substeps
  long ref_events = 0;
  double ref_seconds = 0;       ///< time of the reference solve
  double agree_dop853 = 0;      ///< max |ref(ref_substeps) - ref(ref_check_substeps)|
  double agree_cvode = 0;       ///< max |ref(ref_substeps) - CVODE BDF at ref_cvode_rtol|
  long cvode_ref_events = 0, check_ref_events = 0;
  std::vector<Point> points;
};

/// The methods and settings of a scenario.
std::vector<MethodSpec> MethodsFor(const Scenario& s, bool quick);

/// Runs the sweep over the four scenarios (case 1, 2 x sampled, continuous).
std::vector<ScenarioResult> RunSweep(const SweepOptions& opt);

/// The cheapest time [s] at which a method family reaches `target` error on
/// its work-precision curve: log-log interpolation between consecutive
/// settings that bracket the target, or a measured point at or below it.
struct CostAtAccuracy {
  double seconds = std::numeric_limits<double>::infinity();  ///< inf: never reached
  std::string how;  ///< e.g. "interpolated between 1e-06 (2.1e-06 rad) and 1e-07 (3.2e-07 rad)"
};
CostAtAccuracy CostAt(const std::vector<Point>& points, Family family, double target, bool use_cpu = false);

}  // namespace tra::bench
