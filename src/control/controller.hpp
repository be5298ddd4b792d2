// The controllers of docs/model.md section 4: PID and the adaptive integral
// sliding-mode controller (AISMC), sampled and continuous.
#pragma once

#include <cmath>

#include "model/params.hpp"
#include "model/plant.hpp"

namespace tra {

/// sign with sign(0) = 0.
inline double Sign(double x) { return static_cast<double>((x > 0) - (x < 0)); }

/// sat(s, Gamma) = s / Gamma if |s| < Gamma, else sign(s)  (paper eq. 25).
inline double Sat(double s, double Gamma) { return std::fabs(s) < Gamma ? s / Gamma : Sign(s); }

/// u_a = clamp(u_cmd, -u_max, u_max).
inline double Clamp(double u_cmd, double u_max) { return u_cmd > u_max ? u_max : (u_cmd < -u_max ? -u_max : u_cmd); }

/// PID (paper gains kP, kI, kD): u_cmd = -(kP e + kI I + kD ed).
inline double PidLaw(const ControllerParams& c, double e, double integral, double ed) {
  return -(c.kP * e + c.kI * integral + c.kD * ed);
}

/// The offset ed_0 + k1 e_0 of the AISMC's sliding variable, from the errors
/// at t = 0, so that s_0 = 0.
inline double SlidingOffset(const ControllerParams& c, double e0, double ed0) { return ed0 + c.k1 * e0; }

/// The AISMC's sliding variable s = k1 e + ed + k2 I - (ed_0 + k1 e_0)  (paper eq. 18).
inline double SlidingVariable(const ControllerParams& c, double e, double ed, double integral, double s_offset) {
  return c.k1 * e + ed + c.k2 * integral - s_offset;
}

/// The AISMC law u_cmd = (-k2 e - f_hat + phi_d'' - k1 ed - C sw) / l  (paper
/// eq. 22, 25), with sw the switching function's value at s.
inline double AismcLaw(const ControllerParams& c, double l, double e, double ed, double f_hat, double phi_d_ddot,
                       double sw) {
  return (-c.k2 * e - f_hat + phi_d_ddot - c.k1 * ed - c.C * sw) / l;
}

/// What a controller computes at one instant.
struct Command {
  double u_cmd = 0;  ///< the law's output
  double u = 0;      ///< after the actuator limit
  double s = 0;      ///< sliding variable (0 for the PID)
  double f_hat = 0;  ///< disturbance estimate (0 for the PID)
};

/// The sampled controller: call Step at k = 0, 1, 2, ... in order.
///   e_k = y_k - phi_d(t_k), ed_k = r_k - phi_d'(t_k), I_0 = 0, I_k = I_{k-1} + Ts e_{k-1}
///   PID:   u_cmd = -(kP e + kI I + kD ed)
///   AISMC: s = k1 e + ed + k2 I - ed_0 - k1 e_0,
///          u_cmd = (-k2 e - f_hat + phi_d'' - k1 ed - C sw(s)) / l,
///          f_hat_k = f_hat_{k-1} + gamma Ts s_{k-1} (gradient) | s_k (algebraic) | 0 (none)
class SampledController {
 public:
  explicit SampledController(const Params& p) : p_(p), Ts_(p.controller.sample_time) { Reset(); }

  void Reset() {
    k_ = 0;
    integral_ = 0;
    e_prev_ = 0;
    s_prev_ = 0;
    f_hat_ = p_.controller.f_hat_init;
    s_offset_ = 0;
  }

  /// @param y measured angle, @param r measured rate, @param ref reference at t_k.
  Command Step(double y, double r, const ReferenceValue& ref) {
    const ControllerParams& c = p_.controller;
    const double e = y - ref.phi_d;
    const double ed = r - ref.phi_d_dot;
    if (k_ > 0) integral_ += Ts_ * e_prev_;
    Command out;
    if (c.type == ControllerType::kPid) {
      out.u_cmd = PidLaw(c, e, integral_, ed);
    } else {
      if (k_ == 0) s_offset_ = SlidingOffset(c, e, ed);
      const double s = SlidingVariable(c, e, ed, integral_, s_offset_);
      switch (c.adaptation) {
        case Adaptation::kGradient:
          if (k_ > 0) f_hat_ += c.gamma * Ts_ * s_prev_;
          break;
        case Adaptation::kAlgebraic: f_hat_ = s; break;
        case Adaptation::kNone: f_hat_ = 0; break;
      }
      const double sw = c.switching == Switching::kSat ? Sat(s, c.Gamma) : Sign(s);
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
  const Params& p_;
  double Ts_;
  long k_ = 0;
  double integral_ = 0, e_prev_ = 0, s_prev_ = 0, f_hat_ = 0, s_offset_ = 0;
};

/// Branches of the two kinks of the continuous law, held fixed between
/// located crossings so that the right-hand side is smooth on each segment.
struct ContinuousBranches {
  int clamp = 0;  ///< +1 / -1: u_a = +-u_max; 0: u_a = u_cmd
  int sat = 0;    ///< +1 / -1: sw = +-1; 0: sw = s / Gamma
};

/// The continuous law (controller.sample_time = 0) from the exact state and
/// the controller's ODE states I (integral of e) and f_hat.
/// @param s_offset ed(0) + k1 e(0).
inline Command ContinuousCommand(const Params& p, const ReferenceValue& ref, double phi, double omega, double integral,
                                 double f_hat_state, double s_offset, ContinuousBranches br) {
  const ControllerParams& c = p.controller;
  const double e = phi - ref.phi_d;
  const double ed = omega - ref.phi_d_dot;
  Command out;
  if (c.type == ControllerType::kPid) {
    out.u_cmd = PidLaw(c, e, integral, ed);
  } else {
    const double s = SlidingVariable(c, e, ed, integral, s_offset);
    const double f_hat = c.adaptation == Adaptation::kGradient ? f_hat_state
                         : c.adaptation == Adaptation::kAlgebraic ? s
                                                                  : 0.0;
    const double sw = br.sat == 0 ? s / c.Gamma : static_cast<double>(br.sat);
    out.u_cmd = AismcLaw(c, p.plant.l, e, ed, f_hat, ref.phi_d_ddot, sw);
    out.s = s;
    out.f_hat = f_hat;
  }
  out.u = br.clamp == 0 ? out.u_cmd : br.clamp * p.actuator.u_max;
  return out;
}

}  // namespace tra
