#include "linear/state_space.hpp"

#include <cmath>
#include <stdexcept>

#include <unsupported/Eigen/MatrixFunctions>

namespace tra::linear {

Eigen::MatrixXcd StateSpace::Transfer(std::complex<double> lambda) const {
  const Eigen::Index n = states();
  if (n == 0) return D.cast<std::complex<double>>();
  Eigen::MatrixXcd m = -A.cast<std::complex<double>>();
  m.diagonal().array() += lambda;
  const Eigen::MatrixXcd x = m.partialPivLu().solve(B.cast<std::complex<double>>());
  return C.cast<std::complex<double>>() * x + D.cast<std::complex<double>>();
}

Eigen::MatrixXcd StateSpace::FrequencyResponse(double w) const {
  const std::complex<double> lambda = discrete() ? std::polar(1.0, w * Ts) : std::complex<double>(0.0, w);
  return Transfer(lambda);
}

StateSpace DiscretiseZoh(const StateSpace& plant, double Ts) {
  if (plant.discrete()) throw std::invalid_argument("DiscretiseZoh: the plant is already sampled");
  if (!(Ts > 0) || !std::isfinite(Ts)) throw std::invalid_argument("DiscretiseZoh: Ts must be > 0");
  const Eigen::Index n = plant.A.rows(), m = plant.B.cols();
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + m, n + m);
  aug.topLeftCorner(n, n) = plant.A * Ts;
  aug.topRightCorner(n, m) = plant.B * Ts;
  const Eigen::MatrixXd e = aug.exp();
  StateSpace d;
  d.A = e.topLeftCorner(n, n);
  d.B = e.topRightCorner(n, m);
  d.C = plant.C;
  d.D = plant.D;
  d.Ts = Ts;
  return d;
}

StateSpace BehindLag(const StateSpace& plant, double tau) {
  if (plant.B.cols() != 1) throw std::invalid_argument("BehindLag: the plant must have one input");
  if (!(tau > 0) || !std::isfinite(tau)) throw std::invalid_argument("BehindLag: tau must be > 0");
  const Eigen::Index n = plant.A.rows();
  StateSpace lagged;
  lagged.A = Eigen::MatrixXd::Zero(n + 1, n + 1);
  lagged.A.topLeftCorner(n, n) = plant.A;
  lagged.A.topRightCorner(n, 1) = plant.B;
  lagged.A(n, n) = -1.0 / tau;
  lagged.B = Eigen::MatrixXd::Zero(n + 1, 1);
  lagged.B(n, 0) = 1.0 / tau;
  lagged.C = Eigen::MatrixXd::Zero(plant.C.rows(), n + 1);
  lagged.C.leftCols(n) = plant.C;
  lagged.D = plant.D;
  lagged.Ts = plant.Ts;
  return lagged;
}

StateSpace DiscretiseZohLagged(const StateSpace& plant, double tau, double Ts) {
  if (plant.discrete()) throw std::invalid_argument("DiscretiseZohLagged: the plant is already sampled");
  const StateSpace lagged = BehindLag(plant, tau);
  const Eigen::Index n = plant.A.rows();
  if (tau * plant.A.lpNorm<1>() > 0.1) return DiscretiseZoh(lagged, Ts);
  const StateSpace alone = DiscretiseZoh(plant, Ts);
  const double alpha = std::exp(-Ts / tau);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  // tau A + I is within 0.1 of I in norm, so the solve is well conditioned.
  const Eigen::MatrixXd M = (tau * plant.A + I).partialPivLu().solve(tau * (alone.A - alpha * I) * plant.B);
  StateSpace d;
  d.A = Eigen::MatrixXd::Zero(n + 1, n + 1);
  d.A.topLeftCorner(n, n) = alone.A;
  d.A.topRightCorner(n, 1) = M;
  d.A(n, n) = alpha;
  d.B = Eigen::MatrixXd::Zero(n + 1, 1);
  d.B.topRows(n) = alone.B - M;
  d.B(n, 0) = 1.0 - alpha;
  d.C = lagged.C;
  d.D = lagged.D;
  d.Ts = Ts;
  return d;
}

}  // namespace tra::linear
