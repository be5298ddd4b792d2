// The plant of docs/model.md section 1 and the reference of section 2, as plain
// functions of the state: no integrator, no controller.
#pragma once

#include <cmath>

#include "model/events.hpp"
#include "model/params.hpp"

namespace tra {

/// phi_d and its first two time derivatives [rad, rad/s, rad/s^2]: constant, or
/// offset + amplitude cos(omega t + phase) with its exact derivatives.
struct ReferenceValue {
  double phi_d = 0, phi_d_dot = 0, phi_d_ddot = 0;
};

inline ReferenceValue EvaluateReference(const ReferenceParams& r, double t) {
  if (r.type == ReferenceType::kConstant) return {DegToRad(r.value_deg), 0.0, 0.0};
  const double a = DegToRad(r.amplitude_deg);
  // With phase_deg = 0 the argument is omega t exactly (x + 0.0 == x), so a
  // run without a phase is bit for bit the run before the phase existed.
  const double arg = r.omega * t + DegToRad(r.phase_deg);
  const double c = std::cos(arg), s = std::sin(arg);
  return {DegToRad(r.offset_deg) + a * c, -a * r.omega * s, -a * r.omega * r.omega * c};
}

/// The roll angle phi [rad] with its sine and cosine, computed once for every
/// function of the plant that needs them at that angle.
struct Angle {
  double phi = 0, sin = 0, cos = 1;
  Angle() = default;
  explicit Angle(double phi_rad) : phi(phi_rad), sin(std::sin(phi_rad)), cos(std::cos(phi_rad)) {}
};

/// f_r = l_m m g cos(phi) / J_m  (paper eq. 28).
inline double Disturbance(const Params& p, const Angle& phi, double l_m) {
  return l_m * p.mass.m * p.plant.g * phi.cos / p.mass.J_m;
}
inline double Disturbance(const Params& p, double phi, double l_m) {
  return l_m * p.mass.m * p.plant.g * std::cos(phi) / p.mass.J_m;
}

/// Discrete state of the sliding mass.
struct MassMode {
  enum Motion { kStuck = 0, kSlipPlus = 1, kSlipMinus = -1, kFree = 2 };
  Motion motion = kStuck;  ///< kFree only with mass.friction = paper
  int stop = 0;            ///< +1 / -1 resting at the +l_max / -l_max stop, else 0 (only when kStuck)

  /// The value written as mass_mode: +1 / -1 moving toward +l / -l, 0 at rest.
  int Reported(double v_m) const {
    if (motion == kFree) return (v_m > 0) - (v_m < 0);
    return motion == kStuck ? 0 : static_cast<int>(motion);
  }
};

/// Acceleration of the mass along the wing in the given mode.
inline double MassAcceleration(const MassParams& m, double g, MassMode mode, const Angle& phi) {
  const double s = phi.sin, c = phi.cos;
  switch (mode.motion) {
    case MassMode::kSlipPlus: return g * (s - m.mu_k * c);
    case MassMode::kSlipMinus: return g * (s + m.mu_k * c);
    case MassMode::kFree: return g * s - m.mu_k * g * c;
    case MassMode::kStuck: break;
  }
  return 0.0;
}
inline double MassAcceleration(const MassParams& m, double g, MassMode mode, double phi) {
  return MassAcceleration(m, g, mode, Angle(phi));
}

/// Number of root functions of the mass (fixed slots, inactive ones constant).
constexpr int kMassRoots = 4;

/// Direction in which each slot's root counts (CVodeSetRootDirection).
/// Coulomb: 0 = mode*v_m falls to 0, 1 = mode*l_m - l_max rises to 0,
///          2 = sin - mu_s cos rises (break+), 3 = -sin - mu_s cos rises (break-).
/// Paper:   0 = -l_m - l_max rises (stop-), 1 = l_m - l_max rises (stop+),
///          2 = a_m rises at the - stop (break+), 3 = -a_m rises at the + stop (break-).
void MassRootDirections(Friction friction, int* directions);

/// Evaluates the kMassRoots slots at the state (phi, l_m, v_m).
void MassRoots(const MassParams& m, double g, MassMode mode, const Angle& phi, double l_m, double v_m, double* out);
inline void MassRoots(const MassParams& m, double g, MassMode mode, double phi, double l_m, double v_m, double* out) {
  MassRoots(m, g, mode, Angle(phi), l_m, v_m, out);
}

/// The mode at t = 0 (docs/model.md section 1, "initial mode").
MassMode InitialMassMode(const MassParams& m, double phi0);

/// Applies the transition of root slot `slot`: changes the mode and, at a
/// stop or a stick, sets l_m and v_m exactly. Writes the events of the
/// transition into `kinds` and returns how many there are (0, 1 or 2: a mass
/// that hits a stop while already pushed back inward leaves it at once,
/// stop+ then break-, or stop- then break+).
int ApplyMassRoot(const MassParams& m, int slot, double phi, MassMode& mode, double& l_m, double& v_m,
                  EventKind kinds[2]);

}  // namespace tra
