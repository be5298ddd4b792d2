// The accuracy suite: the scenarios on which the simulator is checked against
// the independent reference solution (reference_solver.hpp), and the
// comparison itself. Shared by tests/sim/accuracy_test.cpp, which asserts the
// contract with its margin at the default tolerances, and by the benchmark
// (tests/bench/tolerance.cpp), which sweeps the tolerances over the same
// scenarios to choose those defaults.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "model/noise.hpp"
#include "model/params.hpp"
#include "sim/simulator.hpp"
#include "support/reference_solver.hpp"

namespace tra::testing {

/// The accuracy contract (docs/model.md): every grid row within 1e-6 rad in phi
/// and 1e-6 m in l_m, every mass event within 1e-6 s.
inline constexpr double kContractPhi = 1e-6;    // rad
inline constexpr double kContractLm = 1e-6;     // m
inline constexpr double kContractEvent = 1e-6;  // s
/// The factor the default tolerances keep below the contract on every
/// scenario of the suite: the errors of the default must be at most
/// contract / kDefaultMargin.
inline constexpr double kDefaultMargin = 10.0;
/// DOP853 steps per grid interval of the reference: truncation error
/// ~ (h lambda)^9 at h = Ts / 20, far below 1e-9.
inline constexpr int kReferenceSubsteps = 20;

using OptionList = std::vector<std::pair<std::string, std::string>>;

/// One scenario: options applied to the defaults (Params{}) in order.
struct AccuracyScenario {
  std::string name;
  OptionList options;
  /// Also compare the applied input u of every row (docs/model.md 7: the delayed,
  /// lagged input) to 1e-6 relative; off where a switching decision may flip.
  bool check_u = false;
  bool continuous() const;  ///< sets controller.sample_time = 0
  /// The factor its errors must keep below the contract: kDefaultMargin, or
  /// 1 for the sampled sign-switching law (controller.switching=sign), whose
  /// command jumps by 2 C / l at almost every sample: a sample whose s is
  /// within the integration error of zero flips one switching decision, so
  /// its error is not proportional to the tolerance (CVODE at rtol 1e-10:
  /// 2e-7 rad; dopri5, which lands on every sample, 3e-12 rad).
  double RequiredMargin() const;
};

/// The sampled-controller scenarios (every option of the model, both
/// integrators, both hold methods).
const std::vector<AccuracyScenario>& SampledAccuracyScenarios();
/// The continuous-controller scenarios.
const std::vector<AccuracyScenario>& ContinuousAccuracyScenarios();

/// Params{} with the scenario's options applied.
/// @throws std::invalid_argument if an option is refused.
Params ScenarioParams(const OptionList& options);

/// How a run of the simulator compares with the reference.
struct AccuracyResult {
  bool ok = false;      ///< the run succeeded and matches in structure (rows, times, modes, events)
  std::string failure;  ///< why not, when !ok
  double phi = 0;       ///< max over rows |phi - phi_ref| [rad]
  double phi_at = 0;    ///< the time of that row [s]
  double l_m = 0;       ///< max over rows |l_m - l_m_ref| [m]
  double event = 0;     ///< max over events |t - t_ref| [s]
  double effort_rel = 0;  ///< |effort - effort_ref| / max(1, effort_ref)
  double u_rel = 0;     ///< max over rows |u - u_ref| / max(1, |u_ref|)
  long events = 0;      ///< mass events of the reference
  long steps = 0;       ///< integrator steps of the run
  /// The smallest of contract / error over phi, l_m and the event times
  /// (infinite when every error is 0; 0 when !ok).
  double Margin() const;
};

/// Runs `p` on `simulator` (rows observed, `noise` replayed in sampled mode)
/// and compares it with `ref`, a ReferenceSimulate of the same p and noise.
AccuracyResult MeasureAccuracy(Simulator& simulator, const Params& p, const std::vector<NoiseSample>& noise,
                               const ReferenceSolution& ref);

/// The noise both the run and the reference replay (empty in continuous mode).
std::vector<NoiseSample> ScenarioNoise(const Params& p);

}  // namespace tra::testing
