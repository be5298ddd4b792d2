// The exact zero-order-hold discretisation (src/linear/state_space.cpp)
// against a fine-step integration of the continuous plant, and the transfer
// function against its closed form.
#include "linear/state_space.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tra::linear {
namespace {

// The plant of docs/model.md 8 with a lag: (dphi, domega, u_a),
// dphi'' = l eta u_a + a dphi, u_a' = (u - u_a) / tau.
StateSpace LaggedPlant(double a, double b, double tau) {
  StateSpace g;
  g.A = Eigen::MatrixXd::Zero(3, 3);
  g.A(0, 1) = 1;
  g.A(1, 0) = a;
  g.A(1, 2) = b;
  g.A(2, 2) = -1 / tau;
  g.B = Eigen::MatrixXd::Zero(3, 1);
  g.B(2, 0) = 1 / tau;
  g.C = Eigen::MatrixXd::Identity(2, 3);
  g.D = Eigen::MatrixXd::Zero(2, 1);
  return g;
}

// x(Ts) from x0 under the constant input u, classical RK4 with n steps.
Eigen::VectorXd Integrate(const StateSpace& g, Eigen::VectorXd x, double u, double ts, int n) {
  const double h = ts / n;
  auto f = [&](const Eigen::VectorXd& y) -> Eigen::VectorXd { return g.A * y + g.B * u; };
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

TEST(Zoh, MatchesAFineStepIntegrationOfTheContinuousPlant) {
  // Unstable (a > 0) and oscillatory (a < 0) plants, with and without lag,
  // at the default Ts and at a coarse one.
  for (double a : {-1.026, 2.5}) {
    for (double ts : {0.001, 0.05}) {
      const StateSpace g = LaggedPlant(a, 0.5 * 0.8, 0.02);
      const StateSpace d = DiscretiseZoh(g, ts);
      ASSERT_TRUE(d.discrete());
      EXPECT_EQ(d.Ts, ts);
      Eigen::VectorXd x0(3);
      x0 << 0.01, -0.3, 4.0;
      const double u = 7.5;
      // RK4 at h = Ts / 2000: error ~ (h |lambda|)^5 per step, |lambda| <= 50: < 1e-16 in total.
      const Eigen::VectorXd fine = Integrate(g, x0, u, ts, 2000);
      const Eigen::VectorXd zoh = d.A * x0 + d.B * u;
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(zoh(i), fine(i), 1e-12) << "a " << a << " Ts " << ts << " i " << i;
    }
  }
}

TEST(Zoh, DoubleIntegratorInClosedForm) {
  // x'' = u: Ad = [[1, T], [0, 1]], Bd = [T^2 / 2, T].
  StateSpace g{Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(2, 1), Eigen::MatrixXd::Identity(2, 2),
               Eigen::MatrixXd::Zero(2, 1), 0.0};
  g.A(0, 1) = 1;
  g.B(1, 0) = 1;
  const double T = 0.1;
  const StateSpace d = DiscretiseZoh(g, T);
  EXPECT_NEAR(d.A(0, 0), 1, 1e-15);
  EXPECT_NEAR(d.A(0, 1), T, 1e-15);
  EXPECT_NEAR(d.A(1, 0), 0, 1e-15);
  EXPECT_NEAR(d.A(1, 1), 1, 1e-15);
  EXPECT_NEAR(d.B(0, 0), T * T / 2, 1e-15);
  EXPECT_NEAR(d.B(1, 0), T, 1e-15);
  // Transfer to the angle at z: T^2 (z + 1) / (2 (z - 1)^2).
  const std::complex<double> z(0.3, 0.8);
  EXPECT_NEAR(std::abs(d.Transfer(z)(0, 0) - T * T * (z + 1.0) / (2.0 * (z - 1.0) * (z - 1.0))), 0, 1e-15);
  EXPECT_THROW(DiscretiseZoh(d, T), std::invalid_argument);
  EXPECT_THROW(DiscretiseZoh(g, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace tra::linear
