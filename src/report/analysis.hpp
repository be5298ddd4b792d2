// Closed-form numbers the report sets beside the simulations, each a
// consequence of MODEL.md that the text uses to explain a difference from
// the paper. They are tested against hand-computed values.
#pragma once

#include <complex>
#include <vector>

#include "model/params.hpp"

namespace tra::report {

/// Bound on |phi''| whatever the controller, within the actuator limit:
/// l u_max + m g l_max / J_m (the second term the largest |f_r|, mass at a stop) [rad/s^2].
double MaxRollAcceleration(const Params& p);

/// Lower bound on the RMSE [rad] (MODEL.md section 6, mean over k = 0..N) of
/// ANY controller whose output obeys |u| <= u_max. The error obeys
/// |e''| <= a = MaxRollAcceleration + max|phi_d''|, so
///   |e(t)| >= max(0, |e(0)| - |e'(0)| t - a t^2 / 2),
/// and the bound is the RMS of that over the sample grid. The measurement
/// noise and the mass's motion can only add to it.
double RmseLowerBound(const Params& p);

/// Roots of the PID loop's characteristic polynomial with a constant
/// reference and disturbance: s^3 + l kD s^2 + l kP s + l kI (phi'' = l u + f_r,
/// u = -(kP e + kI integral e + kD e'), continuous-time approximation of the
/// 1 kHz loop). Sorted by real part, slowest (closest to 0) first.
std::vector<std::complex<double>> PidPoles(const Params& p);

/// Roots of the AISMC sliding-surface dynamics on s = const: e'' + k1 e' + k2 e = 0.
/// Slowest first.
std::vector<std::complex<double>> SurfacePoles(const Params& p);

/// Deflection a constant disturbance f causes in the PID loop before the
/// integral removes it: f / (l kP) [rad] for f [rad/s^2].
double PidStaticDeflection(const Params& p, double f);

/// Gain from the angle measurement to u [1/s^2]: kP for the PID, and for
/// the AISMC inside the boundary layer (|s| < Gamma) (k2 + C k1 / Gamma) / l.
double NoiseGain(const Params& p);

/// Expected total variation of u that white angle noise of std sigma alone
/// produces over the N sample intervals: N E|G (n_k - n_(k-1))| = N G sigma 2/sqrt(pi).
/// Other contributions to u add to it (E|a + X| >= E|X| for symmetric X).
double NoiseTotalVariation(const Params& p);

/// Time constant of the gradient adaptation inside the boundary layer:
/// s' = f_r - f_hat - C s / Gamma settles fast to s = Gamma (f_r - f_hat) / C,
/// so f_hat' = gamma s = (f_r - f_hat) / tau with tau = C / (gamma Gamma) [s].
double AdaptationTimeConstant(const Params& p);

/// With the algebraic law f_hat = s the same balance gives f_hat = f_r / (1 + C / Gamma):
/// the fraction of f_r that f_hat then estimates.
double AlgebraicEstimateFraction(const Params& p);

/// Angle beyond which a resting mass breaks away: atan(mu_s) [rad].
double BreakAwayAngle(const Params& p);

}  // namespace tra::report
