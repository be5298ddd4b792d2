// The exact first derivatives of a run with respect to numeric options
// (sim.sensitivity): of every state along the trajectory and of the
// differentiable metrics, with the event times' derivatives and the jump
// conditions at every located event, and the reason where a derivative does
// not exist.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "model/params.hpp"
#include "model/params_of.hpp"
#include "model/unset.hpp"

namespace tra {

/// The trajectory columns whose derivatives a run gives, in this order for
/// each option: the states and the commands of trajectory.csv.
constexpr int kTangentColumns = 8;
inline const char* const kTangentColumnNames[kTangentColumns] = {"phi", "phi_dot", "l_m", "l_m_dot",
                                                                 "u_cmd", "u", "s", "f_hat"};

/// Where a derivative of the run first fails to exist.
struct Obstruction {
  double t = kUnset;
  std::string kind;    ///< what: clamp, sat, sign, grazing, simultaneous, initial_mode, touch, ...
  std::string reason;  ///< a sentence
  bool found() const { return !kind.empty(); }
};

/// The derivatives of one run.
struct Sensitivity {
  std::vector<std::string> options;
  /// The first obstruction; none when every derivative below exists.
  Obstruction obstruction;
  /// metric -> d metric / d option, one per option, for the metrics whose
  /// derivative exists (absent with an obstruction).
  std::map<std::string, std::vector<double>> gradient;
  /// metric -> why it has no derivative (a tie of the max, a zero step of u
  /// whose derivative is not zero, ...).
  std::map<std::string, std::string> metric_status;
  /// A located transition: a mass event (one per entry of
  /// SimResult::events) or a kink of the continuous law (clamp, sat).
  struct EventDerivative {
    double t = 0;
    std::string kind;
    std::vector<double> dt;  ///< d t_event / d option, one per option
  };
  std::vector<EventDerivative> event_time;  ///< in time order
  /// Whether the run's values are those of the plain run (Simulator::Run) bit
  /// for bit. Always with dopri5; with CVODES unless the sensitivities'
  /// corrector refreshed the Jacobian the state shares or failed a step
  /// (then the state's steps, and its values within the tolerance, differ).
  bool plain_values = true;
  /// "ok", or the obstruction's reason with its time and kind.
  std::string Status() const;
};

/// Called once per grid row with the derivatives of the trajectory columns:
/// d[option * kTangentColumns + column]. `valid` is false from the first
/// obstruction on (the numbers are then not derivatives).
using TangentObserver = std::function<void(double t, const double* d, bool valid)>;

}  // namespace tra
