// The margins of a textbook loop worked out by hand: the double integrator
// x'' = u under the zero-order hold at T, with the PD law u = -(kp x + kd x')
// on the measured angle and rate.
//
//   L(z) = kp T^2 (z + 1) / (2 (z - 1)^2) + kd T / (z - 1).
// On z = e^(j theta), theta = w T, with c = cos(theta / 2), s = sin(theta / 2):
//   L = -kp T^2 c^2 / (4 s^2) - kd T / 2 + j (c / (4 s)) T (kp T - 2 kd),
// so (kp T != 2 kd) L is real only at theta = pi, L(-1) = -kd T / 2:
//   the upper gain margin is 2 / (kd T) at the Nyquist frequency pi / T;
// and |L|^2 = alpha^2 + beta^2, alpha = kp T^2 c / (4 s^2), beta = kd T / (2 s),
// so |L| = 1 where x = s^2 solves 16 x^2 + (kp^2 T^4 - 4 kd^2 T^2) x - kp^2 T^4 = 0.
#include "linear/margins.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tra::linear {
namespace {

constexpr double kPi = 3.14159265358979323846;

// L as a state-space loop: state (x, x'), input u, output -(-kp x - kd x') = kp x + kd x'.
StateSpace PdLoop(double kp, double kd, double T) {
  StateSpace l;
  l.A = Eigen::MatrixXd::Identity(2, 2);
  l.A(0, 1) = T;
  l.B = Eigen::MatrixXd(2, 1);
  l.B << T * T / 2, T;
  l.C = Eigen::MatrixXd(1, 2);
  l.C << kp, kd;
  l.D = Eigen::MatrixXd::Zero(1, 1);
  l.Ts = T;
  return l;
}

TEST(Margins, DiscretisedDoubleIntegratorUnderPdByHand) {
  const double kp = 1.0, kd = 2.0, T = 0.1;
  const Margins m = LoopMargins(PdLoop(kp, kd, T));

  // Gain margin: 2 / (kd T) = 10, i.e. 20 dB, at w = pi / T.
  ASSERT_TRUE(m.upper_gain_margin_db);
  EXPECT_NEAR(*m.upper_gain_margin_db, 20.0 * std::log10(2.0 / (kd * T)), 1e-9);
  EXPECT_NEAR(*m.upper_phase_crossover, kPi / T, 1e-9);
  EXPECT_FALSE(m.lower_gain_margin_db);

  // Gain crossover from the quadratic in x = sin^2(w T / 2).
  const double b = kp * kp * std::pow(T, 4) - 4 * kd * kd * T * T;
  const double x = (-b + std::sqrt(b * b + 64 * kp * kp * std::pow(T, 4))) / 32;
  const double theta = 2 * std::asin(std::sqrt(x));
  const double wc = theta / T;
  const double c = std::cos(theta / 2), s = std::sin(theta / 2);
  const double re = -kp * T * T * c * c / (4 * s * s) - kd * T / 2;
  const double im = c / (4 * s) * T * (kp * T - 2 * kd);
  EXPECT_NEAR(re * re + im * im, 1.0, 1e-12);  // the hand formula itself
  const double pm = std::atan2(im, re) + kPi;  // in (0, pi): re < 0, im < 0
  ASSERT_TRUE(m.gain_crossover);
  EXPECT_NEAR(*m.gain_crossover, wc, 1e-9);
  EXPECT_NEAR(*m.phase_margin_deg, pm * 180 / kPi, 1e-9);
  EXPECT_NEAR(*m.delay_margin_s, pm / wc, 1e-9);
  EXPECT_NEAR(*m.delay_margin_samples, pm / wc / T, 1e-9);
  EXPECT_NEAR(*m.delay_margin_fraction, pm / wc / T - std::floor(pm / wc / T), 1e-9);
  ASSERT_EQ(m.gain_crossovers.size(), 1u);
  ASSERT_EQ(m.phase_crossovers.size(), 1u);
}

TEST(Margins, PeakSensitivityOfThePdLoop) {
  // Ms = max |1 / (1 + L)| on the unit circle, by a dense scan here.
  const double kp = 1.0, kd = 2.0, T = 0.1;
  const StateSpace l = PdLoop(kp, kd, T);
  double best = 0;
  for (int i = 1; i <= 200000; ++i) {
    const double w = kPi / T * i / 200000.0;
    best = std::fmax(best, 1.0 / std::abs(1.0 + l.FrequencyResponse(w)(0, 0)));
  }
  const Margins m = LoopMargins(l);
  EXPECT_NEAR(m.peak_sensitivity, best, 1e-7);
  EXPECT_GE(m.peak_sensitivity, best - 1e-12);
}

TEST(Margins, ConditionallyStableLoopHasALowerGainMargin) {
  // L(s) = K (s + 1)^2 / s^3: L(jw) = K (j (1 - w^2) - 2 w) / w^3 is real only
  // at w = 1, where L = -2 K. With K = 4 the closed loop s^3 + K s^2 + 2 K s + K
  // is stable (Routh: 2 K^2 > K) and stays so down to K = 1/2: a lower gain
  // margin of 1 / (2 K) = 1/8, no upper one.
  StateSpace l;
  // s^3 x = u: states (x, x', x''), output K (x'' + 2 x' + x).
  l.A = Eigen::MatrixXd::Zero(3, 3);
  l.A(0, 1) = l.A(1, 2) = 1;
  l.B = Eigen::MatrixXd::Zero(3, 1);
  l.B(2, 0) = 1;
  const double K = 4;
  l.C = Eigen::MatrixXd(1, 3);
  l.C << K, 2 * K, K;
  l.D = Eigen::MatrixXd::Zero(1, 1);
  const Margins m = LoopMargins(l, FrequencyRange{1e-3, 1e3, 20000});
  ASSERT_TRUE(m.lower_gain_margin_db);
  EXPECT_NEAR(*m.lower_gain_margin_db, 20 * std::log10(1.0 / (2 * K)), 1e-9);
  EXPECT_NEAR(*m.lower_phase_crossover, 1.0, 1e-9);
  EXPECT_FALSE(m.upper_gain_margin_db);
}

TEST(StableGainRange, ConditionallyStableContinuousLoop) {
  // The loop above: stable for K k > 1/2, i.e. k > 1/8 for K = 4, and for every larger gain.
  StateSpace l;
  l.A = Eigen::MatrixXd::Zero(3, 3);
  l.A(0, 1) = l.A(1, 2) = 1;
  l.B = Eigen::MatrixXd::Zero(3, 1);
  l.B(2, 0) = 1;
  l.C = Eigen::MatrixXd(1, 3);
  l.C << 4, 8, 4;
  l.D = Eigen::MatrixXd::Zero(1, 1);
  const auto range = StableGainRange(l, LoopMargins(l, FrequencyRange{1e-3, 1e3, 20000}));
  ASSERT_TRUE(range);
  EXPECT_NEAR(range->lower, 0.125, 1e-9);
  EXPECT_TRUE(std::isinf(range->upper));
  EXPECT_TRUE(ClosedLoopStable(l, 0.126));
  EXPECT_FALSE(ClosedLoopStable(l, 0.124));
}

TEST(StableGainRange, UnstableFirstOrderSampledLoopByHand) {
  // L(z) = 1 / (z - 1.2): the closed loop of k L has its pole at 1.2 - k, inside the unit circle for
  // 0.2 < k < 2.2. The lower end is L's crossing at w = 0 (L(1) = -5), the upper one at the Nyquist
  // frequency (L(-1) = -1/2.2).
  StateSpace l{Eigen::MatrixXd::Constant(1, 1, 1.2), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
               Eigen::MatrixXd::Zero(1, 1), 0.01};
  const Margins m = LoopMargins(l);
  const auto range = StableGainRange(l, m);
  ASSERT_TRUE(range);
  EXPECT_NEAR(range->lower, 0.2, 1e-12);
  EXPECT_NEAR(range->upper, 2.2, 1e-12);
  // At k = 1 the pole is 0.2: stable. Halved, L is unstable at k = 1 (pole at 1.2 - 0.5): no range.
  StateSpace weak = l;
  weak.C(0, 0) = 0.1;
  EXPECT_FALSE(StableGainRange(weak, LoopMargins(weak)));
}

TEST(StableGainRange, FindsACrossingTheFrequencyGridMissed) {
  // The same loop with the phase crossovers withheld: the eigenvalues between the candidates still find
  // both ends (by bisection), as they would for a crossing between two grid points.
  StateSpace l{Eigen::MatrixXd::Constant(1, 1, 1.2), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
               Eigen::MatrixXd::Zero(1, 1), 0.01};
  Margins none;
  const auto range = StableGainRange(l, none);
  ASSERT_TRUE(range);
  // The w = 0 candidate is still taken from L(1); the Nyquist end is found by the eigenvalues alone.
  EXPECT_NEAR(range->lower, 0.2, 1e-12);
  EXPECT_NEAR(range->upper, 2.2, 1e-10);
}

}  // namespace
}  // namespace tra::linear
