// The model's vocabulary of what happens in a run: the trajectory row written
// at every grid instant and the discrete events of the sliding mass.
#pragma once

namespace tra {

/// One row of trajectory.csv: the state at t and the command computed there.
struct TrajectoryRow {
  double t = 0, phi = 0, phi_dot = 0, l_m = 0, l_m_dot = 0;
  double phi_ref = 0, phi_meas = 0, u_cmd = 0, u = 0, s = 0, f_hat = 0, f_r = 0;
  int mass_mode = 0;  ///< +1 slipping toward +l, -1 toward -l, 0 stuck
};

/// A transition of the sliding mass (docs/model.md section 1).
enum class EventKind { kStick, kReverse, kBreakPlus, kBreakMinus, kStopPlus, kStopMinus };

/// Name used in summary.json: stick, reverse, break+, break-, stop+, stop-.
const char* EventName(EventKind kind);

/// A transition of the mass at time t [s].
struct MassEvent {
  double t = 0;
  EventKind kind = EventKind::kStick;
};

}  // namespace tra
