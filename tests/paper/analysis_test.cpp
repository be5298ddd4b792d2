// The closed-form numbers the report's text relies on, each against hand
// arithmetic or against a simulation in which it must hold.
#include "paper/analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "model/options.hpp"
#include "io/study.hpp"
#include "sim/simulator.hpp"

namespace tra::paper {
namespace {

Params Case(int n, const char* controller) {
  Params p = LoadStudyFile(std::string(TRA_SOURCE_DIR) + "/studies/case" + std::to_string(n) + ".ini");
  SetOption(p, "controller.type", controller);
  return p;
}

TEST(Analysis, MaxRollAcceleration) {
  const Params p = Case(1, "pid");
  // l u_max + m g l_max / J_m = 0.5 * 30 + 3 * 9.81 * 0.5 / 1.25 = 15 + 11.772
  EXPECT_NEAR(MaxRollAcceleration(p), 26.772, 1e-12);
}

TEST(Analysis, RmseLowerBoundMatchesTheContinuousIntegral) {
  // Continuous limit of the bound from rest: e(t) = e0 - a t^2 / 2 until
  // t* = sqrt(2 e0 / a); the integral of its square is e0^2 t* (1 - 2/3 + 1/5)
  // = 8/15 e0^2 t*, so RMSE -> e0 sqrt(8 t* / (15 T)). The grid sum differs by
  // O(Ts / t*) ~ 1 %.
  const Params p = Case(1, "pid");
  const double e0 = DegToRad(5.0), a = MaxRollAcceleration(p), t_star = std::sqrt(2 * e0 / a);
  const double continuous = e0 * std::sqrt(8.0 * t_star / (15.0 * p.sim.t_end));
  EXPECT_NEAR(RmseLowerBound(p), continuous, 0.02 * continuous);
  EXPECT_NEAR(RadToDeg(RmseLowerBound(p)), 0.330, 0.001);
}

TEST(Analysis, RmseLowerBoundIsBelowEveryRunAndGrowsWithTheError) {
  for (int n : {1, 2}) {
    for (const char* c : {"pid", "aismc"}) {
      const Params p = Case(n, c);
      const SimResult r = Simulate(p);
      ASSERT_TRUE(r.ok());
      EXPECT_LT(RmseLowerBound(p), r.metrics.rmse_rad) << "case " << n << " " << c;
    }
  }
  const Params p = Case(2, "pid");
  EXPECT_LT(RmseLowerBound(p, 0.1, 0), RmseLowerBound(p, 0.2, 0));
  EXPECT_EQ(RmseLowerBound(p, 0.0, 0.0), 0.0);
}

TEST(Analysis, LargestInitialErrorInvertsTheBound) {
  const Params p = Case(2, "aismc");
  for (double rmse : {0.0048, 0.0207}) {
    const double e0 = LargestInitialError(p, rmse);
    EXPECT_NEAR(RmseLowerBound(p, e0, 0.0), rmse, 1e-9);
    EXPECT_GT(RmseLowerBound(p, e0 * 1.001, 0.0), rmse);
  }
}

TEST(Analysis, PolesOfThePaperGains) {
  const Params p = Case(1, "pid");
  const auto pid = PidPoles(p);  // s^3 + 70 s^2 + 125 s + 25
  ASSERT_EQ(pid.size(), 3u);
  for (const auto& s : pid) EXPECT_LT(std::abs(s * s * s + 70.0 * s * s + 125.0 * s + 25.0), 1e-9);
  EXPECT_NEAR(pid[0].real(), -0.2294, 1e-4);  // slowest first
  EXPECT_GT(pid[0].real(), pid[1].real());
  const auto surface = SurfacePoles(p);  // s^2 + 15 s + 40: (-15 -+ sqrt(65)) / 2
  EXPECT_NEAR(surface[0].real(), (-15.0 + std::sqrt(65.0)) / 2.0, 1e-12);
  EXPECT_NEAR(surface[1].real(), (-15.0 - std::sqrt(65.0)) / 2.0, 1e-12);
}

TEST(Analysis, SlidingTransientIsExactWithoutDisturbance) {
  // Continuous AISMC, no noise, the mass held at l = 0 (f_r = 0 exactly) and
  // f_hat = 0: s' = -C sat(s) with s(0) = 0 keeps s = 0, so the error is the
  // surface's e'' + k1 e' + k2 e = 0 and its RMSE the closed form's.
  Params p = Case(1, "aismc");
  SetOption(p, "controller.sample_time", "0");
  SetOption(p, "sensor.noise_std_deg", "0");
  SetOption(p, "mass.l_init", "0");
  SetOption(p, "mass.mu_s", "1");
  SetOption(p, "mass.mu_k", "1");
  const SimResult r = Simulate(p);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.metrics.rmse_rad, SlidingTransientRmse(p), 1e-7 * SlidingTransientRmse(p));
}

TEST(Analysis, NoiseGainAndTotalVariation) {
  const Params pid = Case(1, "pid"), smc = Case(1, "aismc");
  EXPECT_DOUBLE_EQ(NoiseGain(pid), 250.0);
  EXPECT_DOUBLE_EQ(NoiseGain(smc), (40.0 + 15.0 * 15.0 / 0.5) / 0.5);  // 980
  EXPECT_DOUBLE_EQ(RateGain(pid), 140.0);
  EXPECT_DOUBLE_EQ(RateGain(smc), (15.0 + 15.0 / 0.5) / 0.5);  // 90
  // b = 1 - 90 * 0.5 * 0.001 = 0.955; S = 1 + 1.045^2 + 0.045^4 / (1 - 0.955^2);
  // TV = N G sigma sqrt(S) sqrt(2/pi), N = 10000, sigma = 0.115 deg.
  const double energy = 1 + 1.045 * 1.045 + std::pow(0.045, 4) / (1 - 0.955 * 0.955);
  EXPECT_NEAR(NoiseTotalVariation(smc), 10000 * 980.0 * DegToRad(0.115) * std::sqrt(energy * 2 / kPi), 1e-6);
  // Without the rate feedback (b = 1) S = 2: the white-noise value N G sigma 2/sqrt(pi).
  Params no_rate = smc;
  no_rate.controller.k1 = 0;
  no_rate.controller.C = 0;
  no_rate.controller.k2 = 490;  // keeps G = 980
  EXPECT_NEAR(NoiseTotalVariation(no_rate), 10000 * 980.0 * DegToRad(0.115) * 2 / std::sqrt(kPi), 1e-6);
  EXPECT_NEAR(DifferencedRateNoise(pid), std::sqrt(2.0) * DegToRad(0.115) * 140.0 / 0.001, 1e-9);
  EXPECT_NEAR(DifferencedRateNoise(smc), std::sqrt(2.0) * DegToRad(0.115) * 90.0 / 0.001, 1e-9);
}

TEST(Analysis, NoiseAloneGivesThePredictedTotalVariation) {
  // Started on the reference with the mass stuck, u is a constant plus the
  // noise through the controller: TV(u) must match N G sigma 2/sqrt(pi). The
  // statistical spread of the sum over 10^4 samples is about 1 % (seed 1's
  // realised angle noise is 1.1 % above its nominal sigma).
  for (const char* c : {"pid", "aismc"}) {
    Params p = Case(1, c);
    SetOption(p, "sim.phi0_deg", "-5");
    SetOption(p, "mass.mu_s", "1");
    SetOption(p, "mass.mu_k", "1");
    const SimResult r = Simulate(p);
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(r.metrics.tv_u / NoiseTotalVariation(p), 1.0, 0.03) << c;
  }
}

TEST(Analysis, AdaptationTimeConstantPredictsTheEstimate) {
  const Params p = Case(1, "aismc");
  EXPECT_DOUBLE_EQ(AdaptationTimeConstant(p), 30.0);  // C / (gamma Gamma) = 15 / 0.5
  EXPECT_NEAR(AlgebraicEstimateFraction(p), 1.0 / 31.0, 1e-15);
  std::vector<TrajectoryRow> rows;
  const SimResult r = Simulate(p, [&](const TrajectoryRow& row) { rows.push_back(row); });
  ASSERT_TRUE(r.ok());
  const std::vector<double> qs = QuasiSteadyEstimate(p, rows);
  ASSERT_EQ(qs.size(), rows.size());
  EXPECT_EQ(qs[0], p.controller.f_hat_init);
  double gap = 0;
  for (size_t k = 0; k < rows.size(); ++k) gap = std::fmax(gap, std::fabs(rows[k].f_hat - qs[k]));
  EXPECT_LT(gap, 0.05);  // against |f_r| ~ 11.7 and |f_hat(10)| ~ 3.1
}

TEST(Analysis, BreakAwayAngleAndStaticDeflection) {
  const Params p = Case(1, "pid");
  EXPECT_NEAR(RadToDeg(BreakAwayAngle(p)), 4.5739, 1e-4);
  EXPECT_DOUBLE_EQ(PidStaticDeflection(p, -12.5), -0.1);  // f / (l kP) = -12.5 / 125
}

}  // namespace
}  // namespace tra::paper
