// Linear analysis of the closed loop about an operating point (docs/model.md 8):
// the plant linearised with the mass held where it is, the controller's
// linear state-space form (PID, AISMC inside its boundary layer), the exact
// zero-order-hold discretisation, the delay line, the loop broken at the
// plant input, closed-loop poles, margins and the noise-to-input gain.
//
// For a caller that needs margins (e.g. a constraint of an optimiser):
//   const linear::LinearResult r = linear::Analyse(params);      // one simulation for the operating point
//   if (r.margins.upper_gain_margin_db && *r.margins.upper_gain_margin_db >= 6) ...
// or, with an operating point already known, linear::AnalyseAt(params, op),
// which runs no simulation. Both throw UsageError where no linearisation
// exists (see CheckLinearisable).
#pragma once

#include <complex>
#include <optional>
#include <vector>

#include "linear/margins.hpp"
#include "linear/state_space.hpp"
#include "model/params.hpp"

namespace tra::linear {

/// Where the loop is linearised: the state of a simulation at time t.
struct OperatingPoint {
  double t = 0;      ///< [s]
  double phi = 0;    ///< phi* [rad]
  double omega = 0;  ///< roll rate there [rad/s] (not used by the model: the mass is held)
  double l_m = 0;    ///< the mass's position, held constant [m]
  double u_cmd = 0;  ///< the command computed there [rad/s^2]
  double s = 0;      ///< the AISMC's sliding variable there [rad/s]
  int mass_mode = 0; ///< 0 if the mass is at rest there (else it is held all the same)
};

/// The linear model of the loop.
struct LinearModel {
  OperatingPoint op;
  /// a = d f_r / d phi at phi* = -l_m m g sin(phi*) / J_m [1/s^2].
  double a = 0;
  /// Continuous plant: states (dphi, domega[, u_a with actuator.tau > 0]),
  /// input the applied input u, outputs the measured (dphi, domega):
  /// dphi'' = l eta u_a + a dphi, u_a' = (u - u_a) / tau.
  StateSpace plant;
  /// The plant under the zero-order hold at Ts (sampled mode; empty otherwise).
  StateSpace plant_sampled;
  /// The controller: input the measured (dphi, domega) deviations, output the
  /// command deviation; states I (and f_hat with gradient adaptation).
  /// Sampled: the left-rectangle integral of docs/model.md 4.
  StateSpace controller;
  /// L: the applied input, through the plant, the controller and the delay
  /// line z^-d, back to minus the applied input (1 + L = 0 closes the loop).
  /// State: (plant, controller, delay line).
  StateSpace loop;
  /// The closed loop with the angle noise n as input and the applied input u
  /// as output (its state matrix is the closed-loop state matrix).
  StateSpace noise_to_input;
};

/// One closed-loop pole: z (sampled) and s = ln(z) / Ts, or s (continuous).
struct Pole {
  std::complex<double> z;  ///< (sampled mode; equal to s in continuous mode)
  std::optional<std::complex<double>> s;  ///< [1/s]; empty for z = 0
  double damping = 0;            ///< -Re(s) / |s|
  double natural_frequency = 0;  ///< |s| [rad/s]
};

struct LinearResult {
  LinearModel model;
  std::vector<Pole> poles;  ///< the eigenvalues of the closed-loop state matrix, slowest first
  bool stable = false;      ///< every |z| < 1 (every Re s < 0)
  Margins margins;
  /// The loop-gain factors k for which k L is stable, around 1 (stable loops
  /// only): the loop is stable for actuator.effectiveness in
  /// eta (lower, upper). lower > 0: conditionally stable.
  std::optional<GainRange> stable_gain_range;
  /// RMS of u per unit RMS of white angle noise (sampled mode, stable loop):
  /// sqrt(C P C^T + D^2), P = A P A^T + B B^T of noise_to_input.
  std::optional<double> noise_to_input_gain;
};

/// The state at time t_op (default: the end) of the simulation of `p`, read
/// from its grid row nearest to t_op.
/// @throws UsageError if t_op is outside [0, sim.t_end] or the noise file is bad,
///         SimulationFailure if the simulation fails before t_op.
OperatingPoint FindOperatingPoint(const Params& p, std::optional<double> t_op = {});

/// Refuses what has no linearisation: controller.switching = sign (AISMC),
/// an operating point outside the boundary layer (|s| >= Gamma) or with the
/// input limited (|u_cmd| >= u_max), a delay with the continuous controller.
/// @throws UsageError saying which.
void CheckLinearisable(const Params& p, const OperatingPoint& op);

/// The linear model at `op` (CheckLinearisable first).
/// @throws UsageError as CheckLinearisable.
LinearModel BuildModel(const Params& p, const OperatingPoint& op);

/// Poles, margins and the noise gain of the model at `op`; runs no simulation.
/// @throws UsageError as CheckLinearisable.
LinearResult AnalyseAt(const Params& p, const OperatingPoint& op, const FrequencyRange& range = {});

/// The actuator effectiveness range (eta lower, eta upper) over which `r`'s loop is stable, eta = p's
/// actuator.effectiveness; empty when the loop is unstable.
std::optional<GainRange> StableEffectiveness(const Params& p, const LinearResult& r);

/// FindOperatingPoint, then AnalyseAt.
LinearResult Analyse(const Params& p, std::optional<double> t_op = {}, const FrequencyRange& range = {});

/// The controller's continuous linear form (Ts = 0) and its sampled form at
/// Ts (I + Ts A, Ts B, C, D: the left-rectangle integral), of p's controller.
StateSpace ControllerModel(const Params& p);

}  // namespace tra::linear
