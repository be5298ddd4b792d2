// What the benchmark runs: the scenarios (the paper's two cases, sampled and
// continuous) and the methods (the simulator of src/sim with its integrators:
// CVODE in its variants and sim.method=dopri5; and the baselines written here
// on the shared hybrid model of tests/support), each run producing its work
// counters and, on request, phi on the grid.
#pragma once

#include <string>
#include <vector>

#include "model/noise.hpp"
#include "model/params.hpp"
#include "sim/simulator.hpp"

namespace tra::bench {

/// One benchmark problem: parameters and the noise every method replays.
struct Scenario {
  std::string id;     ///< e.g. case1_sampled
  std::string title;  ///< e.g. "Case 1, sampled (1 kHz, noise seed 1)"
  int case_number = 1;
  bool continuous = false;
  Params params;
  std::vector<NoiseSample> noise;  ///< empty in continuous mode
};

/// The paper's Case 1 or 2 (docs/model.md 5) with the AISMC, sampled at 1 kHz with
/// the noise of seed 1, or continuous (sample_time 0, no noise).
/// @param t_end shortened in quick mode.
Scenario MakeScenario(int case_number, bool continuous, double t_end = 10.0);

enum class Family {
  kCvodeAdamsExact,    ///< src/sim, sim.method=adams, sim.hold=exact (the defaults)
  kCvodeAdamsRestart,  ///< sim.method=adams, sim.hold=restart (sampled mode only)
  kCvodeBdfExact,      ///< sim.method=bdf, sim.hold=exact
  kSimDopri5,          ///< src/sim, sim.method=dopri5 (a production method, not a baseline)
  kRk4,                ///< fixed-step classical RK4, m steps per grid interval
  kDop853Fixed,        ///< fixed-step DOP853 (the reference scheme), m steps per grid interval
  kDopri5,             ///< Boost.Odeint runge_kutta_dopri5, controlled, dense output
};

/// Short machine name (CSV, file names) and the legend of the figures.
const char* FamilyId(Family f);
const char* FamilyLegend(Family f);
/// The CVODE families of src/sim.
bool IsCvode(Family f);
/// Runs through src/sim's Simulator (the CVODE families and tra dopri5).
bool IsSimulator(Family f);
/// The setting is a relative tolerance (else a number of steps per interval).
bool HasTolerance(Family f);
/// Every family, in the order of the figures and tables.
const std::vector<Family>& AllFamilies();

/// A method at one setting: a relative tolerance (atol = rtol * kAtolRatio)
/// or a number of fixed steps per grid interval.
struct MethodSpec {
  Family family;
  double setting;
  std::string SettingText() const;  ///< "1e-06" or "m=4"
};

/// atol = rtol * 1e-2, the link of the model's default tolerances
/// (DefaultRtol(), DefaultAtol()).
constexpr double kAtolRatio = 1e-2;

/// The model's default `sim.rtol` and `sim.atol` (src/model/params.hpp): the
/// setting the report calls "the default tolerance".
inline double DefaultRtol() { return Params().sim.rtol; }
inline double DefaultAtol() { return Params().sim.atol; }
/// "rtol 1e-10, atol 1e-12": the model's default tolerances as the report writes them.
std::string DefaultToleranceText();

/// What one run did.
struct RunOutput {
  bool ok = false;
  std::string message;
  long steps = 0, rhs_evals = 0, root_evals = 0, restarts = 0;
  long events = 0;
  double rmse_rad = 0;       ///< a metric, computed by every method the same way
  std::vector<double> phi;   ///< phi on the grid (only when asked for)
};

/// Runs methods on one scenario. Keeps one Simulator (as a Monte Carlo
/// worker would), so repeated CVODE and tra dopri5 runs reuse its
/// integrator memory.
class Runner {
 public:
  explicit Runner(const Scenario& scenario);
  ~Runner();
  /// One simulation. With keep_phi the grid values of phi are returned (that
  /// costs an observer call per row for the simulator, a store for the others):
  /// timed runs do not keep them.
  RunOutput Run(const MethodSpec& method, bool keep_phi);

 private:
  const Scenario& scenario_;
  Simulator simulator_;
};

/// The reference solutions: DOP853 with `substeps` equal steps per grid
/// interval and exact event location (tests/support/reference_solver).
std::vector<double> ReferencePhi(const Scenario& scenario, int substeps, long* events = nullptr);

/// max_k |a_k - b_k|; +infinity if the lengths differ.
double MaxAbsDifference(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace tra::bench
