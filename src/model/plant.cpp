#include "model/plant.hpp"

namespace tra {

void MassRootDirections(Friction friction, int* d) {
  d[0] = friction == Friction::kCoulomb ? -1 : +1;
  d[1] = d[2] = d[3] = +1;
}

void MassRoots(const MassParams& m, double g, MassMode mode, double phi, double l_m, double v_m, double* out) {
  // Inactive slots hold a constant of the sign that never counts as a root.
  const double s = std::sin(phi), c = std::cos(phi);
  if (m.friction == Friction::kCoulomb) {
    const bool slipping = mode.motion == MassMode::kSlipPlus || mode.motion == MassMode::kSlipMinus;
    const double dir = static_cast<double>(mode.motion);
    out[0] = slipping ? dir * v_m : 1.0;
    out[1] = slipping ? dir * l_m - m.l_max : -1.0;
    const bool stuck = mode.motion == MassMode::kStuck;
    out[2] = stuck && mode.stop != +1 ? s - m.mu_s * c : -1.0;
    out[3] = stuck && mode.stop != -1 ? -s - m.mu_s * c : -1.0;
  } else {
    const bool free = mode.motion == MassMode::kFree;
    const double a = g * s - m.mu_k * g * c;
    out[0] = free ? -l_m - m.l_max : -1.0;
    out[1] = free ? l_m - m.l_max : -1.0;
    out[2] = !free && mode.stop == -1 ? a : -1.0;
    out[3] = !free && mode.stop == +1 ? -a : -1.0;
  }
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

bool ApplyMassRoot(const MassParams& m, int slot, double phi, MassMode& mode, double& l_m, double& v_m,
                   EventKind& kind) {
  const double s = std::sin(phi), c = std::cos(phi);
  if (m.friction == Friction::kCoulomb) {
    switch (slot) {
      case 0: {  // velocity reached zero while slipping
        v_m = 0.0;
        if (std::fabs(s) <= m.mu_s * c) {
          mode = {MassMode::kStuck, 0};
          kind = EventKind::kStick;
          return true;
        }
        const MassMode::Motion next = s > 0 ? MassMode::kSlipPlus : MassMode::kSlipMinus;
        const bool reversed = next != mode.motion;
        mode = {next, 0};
        kind = EventKind::kReverse;
        return reversed;  // a touch of zero that slips on the same way is no event
      }
      case 1: {  // end stop, perfectly inelastic
        const int dir = mode.motion == MassMode::kSlipPlus ? 1 : -1;
        l_m = dir * m.l_max;
        v_m = 0.0;
        mode = {MassMode::kStuck, dir};
        kind = dir > 0 ? EventKind::kStopPlus : EventKind::kStopMinus;
        return true;
      }
      case 2:
        mode = {MassMode::kSlipPlus, 0};
        kind = EventKind::kBreakPlus;
        return true;
      case 3:
        mode = {MassMode::kSlipMinus, 0};
        kind = EventKind::kBreakMinus;
        return true;
    }
    return false;
  }
  switch (slot) {
    case 0:
    case 1: {
      const int dir = slot == 1 ? 1 : -1;
      l_m = dir * m.l_max;
      v_m = 0.0;
      mode = {MassMode::kStuck, dir};
      kind = dir > 0 ? EventKind::kStopPlus : EventKind::kStopMinus;
      return true;
    }
    case 2:
      mode = {MassMode::kFree, 0};
      kind = EventKind::kBreakPlus;
      return true;
    case 3:
      mode = {MassMode::kFree, 0};
      kind = EventKind::kBreakMinus;
      return true;
  }
  return false;
}

}  // namespace tra
