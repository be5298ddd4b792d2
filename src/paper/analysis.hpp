// Closed-form numbers the report sets beside the simulations, each a
// consequence of docs/model.md that the text uses to explain a difference from
// the paper. They are tested against hand-computed values.
#pragma once

#include <complex>
#include <vector>

#include "model/events.hpp"
#include "model/params.hpp"

namespace tra::paper {

/// Bound on |phi''| whatever the controller, within the actuator limit:
/// l u_max + m g l_max / J_m (the second term the largest |f_r|, mass at a stop) [rad/s^2].
double MaxRollAcceleration(const Params& p);

/// Lower bound on the RMSE [rad] (docs/model.md section 6, mean over k = 0..N) of
/// ANY controller whose output obeys |u| <= u_max. The error obeys
/// |e''| <= a = MaxRollAcceleration + max|phi_d''|, so
///   |e(t)| >= max(0, |e(0)| - |e'(0)| t - a t^2 / 2),
/// and the bound is the RMS of that over the sample grid. The measurement
/// noise and the mass's motion can only add to it.
double RmseLowerBound(const Params& p);

/// The same bound for an initial error e0 [rad] and rate error ed0 [rad/s]
/// instead of those of p (p gives the grid, the limits and the reference).
double RmseLowerBound(const Params& p, double e0, double ed0);

/// The largest initial error |e(0)| [rad] (with e'(0) = 0) for which the
/// bound does not exceed `rmse` [rad]: any run with an RMSE of `rmse` started
/// at most this far from its reference.
double LargestInitialError(const Params& p, double rmse);

/// RMSE [rad] of the ideal sliding motion alone: s = 0 from t = 0 makes the
/// error obey e'' + k1 e' + k2 e = 0 from e(0), e'(0), whatever the
/// disturbance; this is the RMS of that solution over the sample grid.
double SlidingTransientRmse(const Params& p);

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

/// Gain from the measured rate to u [1/s]: kD for the PID, (k1 + C / Gamma) / l
/// for the AISMC inside the boundary layer.
double RateGain(const Params& p);

/// Expected total variation of u that white angle noise of std sigma alone
/// produces over the N sample intervals. The noise part of u obeys
///   u_k = b u_(k-1) - G (n_k - n_(k-1)),   b = 1 - RateGain l Ts,
/// because u moves the roll rate within the sample and the gyro feeds that
/// back at the next one (the angle's response is O(Ts^2) and neglected). So
/// du = H(z) G n with H = (1 - 1/z)^2 / (1 - b/z), whose impulse response has
/// the energy S = 1 + (2 - b)^2 + (1 - b)^4 / (1 - b^2), and
///   TV = N E|du| = N G sigma sqrt(S) sqrt(2/pi)
/// (S = 2 without the feedback: N G sigma 2/sqrt(pi)). Other contributions to
/// u add to it (E|a + X| >= E|X| for symmetric X).
double NoiseTotalVariation(const Params& p);

/// Standard deviation [rad/s^2] of the change of u from one sample to the
/// next that the angle noise would cause if the rate were the difference
/// quotient of the noisy angle (y_k - y_(k-1)) / Ts instead of a gyro:
/// sqrt(2) sigma (kD for the PID, (k1 + C / Gamma) / l for the AISMC) / Ts,
/// the leading term (the proportional terms add to it).
double DifferencedRateNoise(const Params& p);

/// Time constant of the gradient adaptation inside the boundary layer:
/// s' = f_r - f_hat - C s / Gamma settles fast to s = Gamma (f_r - f_hat) / C,
/// so f_hat' = gamma s = (f_r - f_hat) / tau with tau = C / (gamma Gamma) [s].
double AdaptationTimeConstant(const Params& p);

/// With the algebraic law f_hat = s the same balance gives f_hat = f_r / (1 + C / Gamma):
/// the fraction of f_r that f_hat then estimates.
double AlgebraicEstimateFraction(const Params& p);

/// Angle beyond which a resting mass breaks away: atan(mu_s) [rad].
double BreakAwayAngle(const Params& p);

/// The quasi-steady prediction of f_hat along the sampled f_r of a run:
/// fp_0 = f_hat_init, fp_(k+1) = fp_k + Ts gamma Gamma (f_r,k - fp_k) / C
/// (gradient law; algebraic: f_r,k / (1 + C / Gamma); none: 0). One value per row.
std::vector<double> QuasiSteadyEstimate(const Params& p, const std::vector<TrajectoryRow>& rows);

}  // namespace tra::paper
