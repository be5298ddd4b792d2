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

}  // namespace tra::linear
