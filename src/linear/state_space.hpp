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

}  // namespace tra::linear
