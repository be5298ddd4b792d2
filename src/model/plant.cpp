#include "model/plant.hpp"

namespace tra {

void MassRootDirections(Friction friction, int* d) {
  d[0] = friction == Friction::kCoulomb ? -1 : +1;
  d[1] = d[2] = d[3] = +1;
}

MassMode InitialMassMode(const MassParams& m, double phi0) {
  const double s = std::sin(phi0), c = std::cos(phi0);
  MassMode mode;
  if (m.friction == Friction::kPaper) {
    const double a = s - m.mu_k * c;  // sign of a_m
    if (m.l_init >= m.l_max && m.v_init >= 0 && a >= 0) return {MassMode::kStuck, +1};
    if (m.l_init <= -m.l_max && m.v_init <= 0 && a <= 0) return {MassMode::kStuck, -1};
    return {MassMode::kFree, 0};
  }
  int dir;
  if (m.v_init != 0) {
    dir = m.v_init > 0 ? 1 : -1;
  } else if (std::fabs(s) <= m.mu_s * c) {
    dir = 0;
  } else {
    dir = s > 0 ? 1 : -1;
  }
  // Starting against a stop, moving into it: resting at that stop.
  if (dir != 0 && dir * m.l_init >= m.l_max) return {MassMode::kStuck, dir};
  if (dir == 0) {
    const int stop = m.l_init >= m.l_max ? 1 : m.l_init <= -m.l_max ? -1 : 0;
    return {MassMode::kStuck, stop};
  }
  mode.motion = dir > 0 ? MassMode::kSlipPlus : MassMode::kSlipMinus;
  return mode;
}

namespace {

// After an impact at the `dir` stop: does the tilt already push the mass back
// inward past the break-away threshold? Then it leaves at once.
bool PushedInward(const MassParams& m, int dir, double s, double c) {
  if (m.friction == Friction::kCoulomb) return -dir * s - m.mu_s * c > 0;
  return -dir * (s - m.mu_k * c) > 0;  // paper: a_m points inward
}

}  // namespace

int ApplyMassRoot(const MassParams& m, int slot, double phi, MassMode& mode, double& l_m, double& v_m,
                  EventKind kinds[2]) {
  const double s = std::sin(phi), c = std::cos(phi);
  const bool coulomb = m.friction == Friction::kCoulomb;
  // Slots that put the mass against a stop: coulomb 1, paper 0 (-) and 1 (+).
  if ((coulomb && slot == 1) || (!coulomb && (slot == 0 || slot == 1))) {
    const int dir = coulomb ? (mode.motion == MassMode::kSlipPlus ? 1 : -1) : (slot == 1 ? 1 : -1);
    l_m = dir * m.l_max;
    v_m = 0.0;  // perfectly inelastic
    kinds[0] = dir > 0 ? EventKind::kStopPlus : EventKind::kStopMinus;
    if (PushedInward(m, dir, s, c)) {
      mode = {coulomb ? (dir > 0 ? MassMode::kSlipMinus : MassMode::kSlipPlus) : MassMode::kFree, 0};
      kinds[1] = dir > 0 ? EventKind::kBreakMinus : EventKind::kBreakPlus;
      return 2;
    }
    mode = {MassMode::kStuck, dir};
    return 1;
  }
  if (coulomb && slot == 0) {  // velocity reached zero while slipping
    v_m = 0.0;
    if (std::fabs(s) <= m.mu_s * c) {
      mode = {MassMode::kStuck, 0};
      kinds[0] = EventKind::kStick;
      return 1;
    }
    const MassMode::Motion next = s > 0 ? MassMode::kSlipPlus : MassMode::kSlipMinus;
    const bool reversed = next != mode.motion;
    mode = {next, 0};
    kinds[0] = EventKind::kReverse;
    return reversed ? 1 : 0;  // a touch of zero that slips on the same way is no event
  }
  if (slot == 2 || slot == 3) {  // break-away from rest (coulomb) or from a stop (paper)
    const bool plus = slot == 2;
    mode = {coulomb ? (plus ? MassMode::kSlipPlus : MassMode::kSlipMinus) : MassMode::kFree, 0};
    kinds[0] = plus ? EventKind::kBreakPlus : EventKind::kBreakMinus;
    return 1;
  }
  return 0;
}

}  // namespace tra
