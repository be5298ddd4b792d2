// The plant of docs/model.md section 1 and the reference of section 2, as plain
// functions of the state: no integrator, no controller.
#pragma once

#include <cmath>
#include <utility>

#include "model/events.hpp"
#include "model/params.hpp"

namespace tra {

/// phi_d and its first two time derivatives [rad, rad/s, rad/s^2]: constant, or
/// offset + amplitude cos(omega t + phase) with its exact first and second derivatives.
template <class T>
struct ReferenceValueT {
  T phi_d = 0, phi_d_dot = 0, phi_d_ddot = 0;
};
using ReferenceValue = ReferenceValueT<double>;

/// The scalar of an expression mixing a and b (double, or a Dual of src/sim/dual.hpp).
template <class A, class B>
using Promote = decltype(std::declval<A>() * std::declval<B>());

/// deg * pi / 180 for any scalar: the same value as DegToRad for a double.
template <class T>
T DegToRadOf(const T& deg) {
  return deg * (kPi / 180.0);
}

/// The reference of `r` (ReferenceParams, or its ParamsOf form) at t.
template <class R, class Time>
auto EvaluateReference(const R& r, const Time& t) -> ReferenceValueT<Promote<decltype(r.omega), Time>> {
  using T = Promote<decltype(r.omega), Time>;
  using std::cos;
  using std::sin;
  if (r.type == ReferenceType::kConstant) return {T(DegToRadOf(r.value_deg)), T(0.0), T(0.0)};
  const auto a = DegToRadOf(r.amplitude_deg);
  // With phase_deg = 0 the argument is omega t exactly (x + 0.0 == x), so a
  // run without a phase is bit for bit the run before the phase existed.
  const T arg = r.omega * t + DegToRadOf(r.phase_deg);
  const T c = cos(arg), s = sin(arg);
  return {T(DegToRadOf(r.offset_deg) + a * c), T(-a * r.omega * s), T(-a * r.omega * r.omega * c)};
}

/// The roll angle phi [rad] with its sine and cosine, computed once for every
/// function of the plant that needs them at that angle.
template <class T>
struct AngleT {
  T phi = 0, sin = 0, cos = 1;
  AngleT() = default;
  explicit AngleT(const T& phi_rad) : phi(phi_rad) {
    using std::cos;
    using std::sin;
    this->sin = sin(phi_rad);
    this->cos = cos(phi_rad);
  }
};
using Angle = AngleT<double>;

/// f_r = l_m m g cos(phi) / J_m  (paper eq. 28).
template <class Pr, class T, class L>
auto Disturbance(const Pr& p, const AngleT<T>& phi, const L& l_m) {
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
template <class M, class G, class T>
auto MassAcceleration(const M& m, const G& g, MassMode mode, const AngleT<T>& phi) {
  using R = Promote<Promote<G, T>, decltype(m.mu_k)>;
  const T& s = phi.sin;
  const T& c = phi.cos;
  switch (mode.motion) {
    case MassMode::kSlipPlus: return R(g * (s - m.mu_k * c));
    case MassMode::kSlipMinus: return R(g * (s + m.mu_k * c));
    case MassMode::kFree: return R(g * s - m.mu_k * g * c);
    case MassMode::kStuck: break;
  }
  return R(0.0);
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
template <class M, class G, class T, class L, class V, class Out>
void MassRoots(const M& m, const G& g, MassMode mode, const AngleT<T>& phi, const L& l_m, const V& v_m, Out* out) {
  // Inactive slots hold a constant of the sign that never counts as a root.
  const T& s = phi.sin;
  const T& c = phi.cos;
  if (m.friction == Friction::kCoulomb) {
    const bool slipping = mode.motion == MassMode::kSlipPlus || mode.motion == MassMode::kSlipMinus;
    const double dir = static_cast<double>(mode.motion);
    out[0] = slipping ? Out(dir * v_m) : Out(1.0);
    out[1] = slipping ? Out(dir * l_m - m.l_max) : Out(-1.0);
    const bool stuck = mode.motion == MassMode::kStuck;
    out[2] = stuck && mode.stop != +1 ? Out(s - m.mu_s * c) : Out(-1.0);
    out[3] = stuck && mode.stop != -1 ? Out(-s - m.mu_s * c) : Out(-1.0);
  } else {
    const bool free = mode.motion == MassMode::kFree;
    const Out a = g * s - m.mu_k * g * c;
    out[0] = free ? Out(-l_m - m.l_max) : Out(-1.0);
    out[1] = free ? Out(l_m - m.l_max) : Out(-1.0);
    out[2] = !free && mode.stop == -1 ? a : Out(-1.0);
    out[3] = !free && mode.stop == +1 ? Out(-a) : Out(-1.0);
  }
}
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
