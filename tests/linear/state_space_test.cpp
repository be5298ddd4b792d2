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

// The plant of LaggedPlant without its lag: (dphi, domega), input u_a.
StateSpace PlantWithoutLag(double a, double b) {
  StateSpace g = LaggedPlant(a, b, 1.0);
  g.A = g.A.topLeftCorner(2, 2).eval();
  g.B = Eigen::MatrixXd::Zero(2, 1);
  g.B(1, 0) = b;
  g.C = Eigen::MatrixXd::Identity(2, 2);
  return g;
}

TEST(ZohLagged, MatchesAFineStepIntegrationForSlowAndFastLags) {
  // Lags slower than the plant's modes (the matrix exponential of the whole) and far faster (the
  // closed form), at the default Ts and a coarse one. RK4 needs h |1/tau| small: h = min(Ts, tau) / 400
  // gives (h / tau)^5 = 1e-13 per step at most.
  for (double a : {-1.026, 2.5}) {
    for (double ts : {0.001, 0.05}) {
      for (double tau : {0.5, 0.02, 1e-3, 1e-4}) {
        const StateSpace d = DiscretiseZohLagged(PlantWithoutLag(a, 0.4), tau, ts);
        const StateSpace whole = LaggedPlant(a, 0.4, tau);
        Eigen::VectorXd x0(3);
        x0 << 0.01, -0.3, 4.0;
        const double u = 7.5;
        const int steps = static_cast<int>(std::ceil(400 * ts / std::min(ts, tau)));
        const Eigen::VectorXd fine = Integrate(whole, x0, u, ts, steps);
        const Eigen::VectorXd zoh = d.A * x0 + d.B * u;
        for (int i = 0; i < 3; ++i)
          EXPECT_NEAR(zoh(i), fine(i), 1e-11 * (1 + std::fabs(fine(i)))) << "a " << a << " Ts " << ts << " tau " << tau
                                                                         << " i " << i;
        EXPECT_EQ(d.C, whole.C);
      }
    }
  }
}

TEST(ZohLagged, TendsToThePlantWithoutLagAsTheLagVanishes) {
  // As tau -> 0 the lag relaxes within the sample: u_a(Ts) = u, and the state's dependence on u_a(0)
  // is M = O(tau). So the rows of x tend to the plain ZOH, with differences of the order tau / Ts,
  // down to tau far below double precision's resolution of Ts, where nothing of the lag is left.
  const StateSpace plain = DiscretiseZoh(PlantWithoutLag(2.5, 0.4), 0.001);
  double previous = 1.0;
  for (double tau : {1e-6, 1e-9, 1e-12, 1e-15, 1e-20, 1e-30, 1e-300}) {
    const StateSpace d = DiscretiseZohLagged(PlantWithoutLag(2.5, 0.4), tau, 0.001);
    ASSERT_TRUE(d.A.allFinite() && d.B.allFinite()) << tau;
    const double dx = (d.A.topLeftCorner(2, 2) - plain.A).cwiseAbs().maxCoeff() +
                      (d.B.topRows(2) + d.A.topRightCorner(2, 1) - plain.B).cwiseAbs().maxCoeff();
    EXPECT_LE(dx, 1e-15) << tau;  // x(Ts) for u_a(0) = u: exactly the plain ZOH
    const double coupling = d.A.topRightCorner(2, 1).cwiseAbs().maxCoeff();
    EXPECT_LE(coupling, 2 * tau * 0.4 * 1.01) << tau;  // |M| <= tau |Phi B| + ...
    EXPECT_LE(coupling, previous) << tau;
    previous = coupling;
    EXPECT_NEAR(d.A(2, 2), std::exp(-0.001 / tau), 1e-300);
    EXPECT_NEAR(d.B(2, 0), 1 - std::exp(-0.001 / tau), 1e-15);
  }
  EXPECT_THROW(DiscretiseZohLagged(PlantWithoutLag(2.5, 0.4), 0.0, 0.001), std::invalid_argument);
  EXPECT_THROW(DiscretiseZohLagged(plain, 1e-3, 0.001), std::invalid_argument);
}

}  // namespace
}  // namespace tra::linear
