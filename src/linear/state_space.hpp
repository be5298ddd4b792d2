// Linear time-invariant systems in state-space form, continuous or sampled,
// and the exact zero-order-hold discretisation of a continuous one.
#pragma once

#include <complex>

#include <Eigen/Dense>

namespace tra::linear {

/// x' = A x + B u, y = C x + D u (Ts = 0), or x_{k+1} = A x_k + B u_k,
/// y_k = C x_k + D u_k sampled at Ts > 0 [s].
struct StateSpace {
  Eigen::MatrixXd A, B, C, D;
  double Ts = 0.0;

  bool discrete() const { return Ts > 0.0; }
  Eigen::Index states() const { return A.rows(); }
  /// The transfer matrix G(lambda) = C (lambda I - A)^-1 B + D at the complex
  /// frequency lambda (s for a continuous system, z for a sampled one).
  Eigen::MatrixXcd Transfer(std::complex<double> lambda) const;
  /// G on the imaginary axis or the unit circle: lambda = j w or e^(j w Ts), w [rad/s].
  Eigen::MatrixXcd FrequencyResponse(double w) const;
};

/// The exact zero-order-hold discretisation of the continuous `plant` at Ts:
/// the input held constant over each sample,
///   expm([[A, B], [0, 0]] Ts) = [[Ad, Bd], [0, I]],  Cd = C, Dd = D,
/// by Eigen's matrix exponential (Pade approximant with scaling and squaring).
/// @throws std::invalid_argument if the plant is not continuous or Ts <= 0.
StateSpace DiscretiseZoh(const StateSpace& plant, double Ts);

/// `plant` (x' = A x + B u_a, single input) behind the first-order lag
/// u_a' = (u - u_a) / tau [s]: states (x, u_a), input u, outputs C x + D u.
/// @throws std::invalid_argument unless single-input and tau > 0.
StateSpace BehindLag(const StateSpace& plant, double tau);

/// The exact zero-order-hold discretisation at Ts of `plant` (x' = A x + B u_a,
/// single input) behind a first-order lag of time constant tau > 0 [s],
/// u_a' = (u - u_a) / tau: states (x, u_a), input the held u. Over one sample
///   u_a(t) = u + (u_a(0) - u) e^(-t / tau),
///   x(Ts)  = Phi x(0) + Gamma u + M (u_a(0) - u),
///   M      = (tau A + I)^-1 tau (Phi - e^(-Ts / tau) I) B,
/// with Phi, Gamma the ZOH of the plant alone. A lag much faster than the plant
/// (tau |A| <= 0.1) takes this closed form, which stays exact as tau -> 0 (the
/// lag's effect on the state is then M = O(tau)); a slower one the matrix
/// exponential of the whole, which is accurate there. A lag far below the
/// sample time thus gives the loop without a lag in the limit, continuously.
/// @throws std::invalid_argument if the plant is not continuous, not
///         single-input, or Ts or tau is not > 0.
StateSpace DiscretiseZohLagged(const StateSpace& plant, double tau, double Ts);

}  // namespace tra::linear
