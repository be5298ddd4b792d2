// The controllers of docs/model.md section 4: PID and the adaptive integral
// sliding-mode controller (AISMC), sampled and continuous.
#pragma once

#include <cmath>

#include "model/params.hpp"
#include "model/plant.hpp"

namespace tra {

/// sign with sign(0) = 0.
template <class T>
double Sign(const T& x) {
  return static_cast<double>((x > 0.0) - (x < 0.0));
}

/// sat(s, Gamma) = s / Gamma if |s| < Gamma, else sign(s)  (paper eq. 25).
template <class S, class G>
Promote<S, G> Sat(const S& s, const G& Gamma) {
  using R = Promote<S, G>;
  using std::fabs;
  return fabs(s) < Gamma ? R(s / Gamma) : R(Sign(s));
}

/// u_a = clamp(u_cmd, -u_max, u_max).
template <class U, class M>
Promote<U, M> Clamp(const U& u_cmd, const M& u_max) {
  using R = Promote<U, M>;
  return u_cmd > u_max ? R(u_max) : (u_cmd < -u_max ? R(-u_max) : R(u_cmd));
}

/// PID (paper gains kP, kI, kD): u_cmd = -(kP e + kI I + kD ed).
template <class C, class T>
auto PidLaw(const C& c, const T& e, const T& integral, const T& ed) {
  return -(c.kP * e + c.kI * integral + c.kD * ed);
}

/// The offset ed_0 + k1 e_0 of the AISMC's sliding variable, from the errors
/// at t = 0, so that s_0 = 0.
template <class C, class T>
auto SlidingOffset(const C& c, const T& e0, const T& ed0) {
  return ed0 + c.k1 * e0;
}

/// The AISMC's sliding variable s = k1 e + ed + k2 I - (ed_0 + k1 e_0)  (paper eq. 18).
template <class C, class T>
auto SlidingVariable(const C& c, const T& e, const T& ed, const T& integral, const T& s_offset) {
  return c.k1 * e + ed + c.k2 * integral - s_offset;
}

/// The AISMC law u_cmd = (-k2 e - f_hat + phi_d'' - k1 ed - C sw) / l  (paper
/// eq. 22, 25), with sw the switching function's value at s.
template <class C, class L, class T>
auto AismcLaw(const C& c, const L& l, const T& e, const T& ed, const T& f_hat, const T& phi_d_ddot, const T& sw) {
  return (-c.k2 * e - f_hat + phi_d_ddot - c.k1 * ed - c.C * sw) / l;
}

/// What a controller computes at one instant.
template <class T>
struct CommandT {
  T u_cmd = 0;  ///< the law's output
  T u = 0;      ///< after the actuator limit
  T s = 0;      ///< sliding variable (0 for the PID)
  T f_hat = 0;  ///< disturbance estimate (0 for the PID)
};
using Command = CommandT<double>;

/// The sampled controller: call Step at k = 0, 1, 2, ... in order.
///   e_k = y_k - phi_d(t_k), ed_k = r_k - phi_d'(t_k), I_0 = 0, I_k = I_{k-1} + Ts e_{k-1}
///   PID:   u_cmd = -(kP e + kI I + kD ed)
///   AISMC: s = k1 e + ed + k2 I - ed_0 - k1 e_0,
///          u_cmd = (-k2 e - f_hat + phi_d'' - k1 ed - C sw(s)) / l,
///          f_hat_k = f_hat_{k-1} + gamma Ts s_{k-1} (gradient) | s_k (algebraic) | 0 (none)
/// Pr is Params (T double) or its ParamsOf form (src/sim/params_of.hpp).
template <class Pr, class T>
class SampledControllerT {
 public:
  explicit SampledControllerT(const Pr& p) : p_(p), Ts_(p.controller.sample_time) { Reset(); }

  void Reset() {
    k_ = 0;
    integral_ = 0;
    e_prev_ = 0;
    s_prev_ = 0;
    f_hat_ = p_.controller.f_hat_init;
    s_offset_ = 0;
  }

  /// @param y measured angle, @param r measured rate, @param ref reference at t_k.
  CommandT<T> Step(const T& y, const T& r, const ReferenceValueT<T>& ref) {
    const auto& c = p_.controller;
    const T e = y - ref.phi_d;
    const T ed = r - ref.phi_d_dot;
    if (k_ > 0) integral_ += Ts_ * e_prev_;
    CommandT<T> out;
    if (c.type == ControllerType::kPid) {
      out.u_cmd = PidLaw(c, e, integral_, ed);
    } else {
      if (k_ == 0) s_offset_ = SlidingOffset(c, e, ed);
      const T s = SlidingVariable(c, e, ed, integral_, s_offset_);
      switch (c.adaptation) {
        case Adaptation::kGradient:
          if (k_ > 0) f_hat_ += c.gamma * Ts_ * s_prev_;
          break;
        case Adaptation::kAlgebraic: f_hat_ = s; break;
        case Adaptation::kNone: f_hat_ = 0; break;
      }
      const T sw = c.switching == Switching::kSat ? T(Sat(s, c.Gamma)) : T(Sign(s));
      out.u_cmd = AismcLaw(c, p_.plant.l, e, ed, f_hat_, ref.phi_d_ddot, sw);
      out.s = s;
      out.f_hat = f_hat_;
      s_prev_ = s;
    }
    out.u = Clamp(out.u_cmd, p_.actuator.u_max);
    e_prev_ = e;
    ++k_;
    return out;
  }

 private:
  const Pr& p_;
  double Ts_;
  long k_ = 0;
  T integral_ = 0, e_prev_ = 0, s_prev_ = 0, f_hat_ = 0, s_offset_ = 0;
};
using SampledController = SampledControllerT<Params, double>;

/// Branches of the two kinks of the continuous law, held fixed between
/// located crossings so that the right-hand side is smooth on each segment.
struct ContinuousBranches {
  int clamp = 0;  ///< +1 / -1: u_a = +-u_max; 0: u_a = u_cmd
  int sat = 0;    ///< +1 / -1: sw = +-1; 0: sw = s / Gamma
};

/// The continuous law (controller.sample_time = 0) from the exact state and
/// the controller's ODE states I (integral of e) and f_hat.
/// @param s_offset ed(0) + k1 e(0).
template <class Pr, class T>
CommandT<T> ContinuousCommand(const Pr& p, const ReferenceValueT<T>& ref, const T& phi, const T& omega,
                              const T& integral, const T& f_hat_state, const T& s_offset, ContinuousBranches br) {
  const auto& c = p.controller;
  const T e = phi - ref.phi_d;
  const T ed = omega - ref.phi_d_dot;
  CommandT<T> out;
  if (c.type == ControllerType::kPid) {
    out.u_cmd = PidLaw(c, e, integral, ed);
  } else {
    const T s = SlidingVariable(c, e, ed, integral, s_offset);
    const T f_hat = c.adaptation == Adaptation::kGradient ? f_hat_state
                    : c.adaptation == Adaptation::kAlgebraic ? s
                                                             : T(0.0);
    const T sw = br.sat == 0 ? T(s / c.Gamma) : T(static_cast<double>(br.sat));
    out.u_cmd = AismcLaw(c, p.plant.l, e, ed, f_hat, ref.phi_d_ddot, sw);
    out.s = s;
    out.f_hat = f_hat;
  }
  out.u = br.clamp == 0 ? out.u_cmd : T(br.clamp * p.actuator.u_max);
  return out;
}

}  // namespace tra
