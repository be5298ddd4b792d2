// One shared suite for every controller (and its sampled and continuous
// forms): zero error gives the expected output, bad gains are refused, the
// output is bounded by the actuator limit. Then law-specific checks.
#include "control/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace tra {
namespace {

struct PidSampled {
  static Params Make() {
    Params p;
    p.controller.type = ControllerType::kPid;
    return p;
  }
  static void BreakGain(Params& p) { p.controller.kP = -1.0; }
};
struct AismcSampled {
  static Params Make() { return Params{}; }
  static void BreakGain(Params& p) { p.controller.Gamma = -0.5; }
};
struct AismcSampledSign {
  static Params Make() {
    Params p;
    p.controller.switching = Switching::kSign;
    return p;
  }
  static void BreakGain(Params& p) { p.controller.k1 = 0.0; }
};
struct AismcSampledAlgebraic {
  static Params Make() {
    Params p;
    p.controller.adaptation = Adaptation::kAlgebraic;
    return p;
  }
  static void BreakGain(Params& p) { p.controller.k2 = -3.0; }
};

// Drives either form of a controller through the same calls.
template <class Traits>
class ControllerSuite : public ::testing::Test {
 protected:
  Params p_ = Traits::Make();
};
using ControllerTypes = ::testing::Types<PidSampled, AismcSampled, AismcSampledSign, AismcSampledAlgebraic>;
TYPED_TEST_SUITE(ControllerSuite, ControllerTypes);

TYPED_TEST(ControllerSuite, DefaultsValidateAndBadGainIsRefused) {
  EXPECT_NO_THROW(this->p_.Validate());
  Params bad = this->p_;
  TypeParam::BreakGain(bad);
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
}

TYPED_TEST(ControllerSuite, ZeroErrorGivesZeroCommand) {
  // On the reference with zero rate error and no disturbance estimate, every
  // law commands exactly phi_d'' / l, which is 0 for a constant reference.
  SampledController c(this->p_);
  const ReferenceValue ref = EvaluateReference(this->p_.reference, 0.0);
  for (int k = 0; k < 100; ++k) {
    const Command cmd = c.Step(ref.phi_d, ref.phi_d_dot, ref);
    ASSERT_EQ(cmd.u_cmd, 0.0) << "k = " << k;
    ASSERT_EQ(cmd.u, 0.0);
    ASSERT_EQ(cmd.s, 0.0);
  }
  // Continuous form, on the reference at t = 0.
  const Command cont = ContinuousCommand(this->p_, ref, ref.phi_d, ref.phi_d_dot, 0.0, 0.0, 0.0, {});
  EXPECT_EQ(cont.u_cmd, 0.0);
}

TYPED_TEST(ControllerSuite, OutputIsBoundedByTheActuatorLimit) {
  SampledController c(this->p_);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> big(-2.0, 2.0);
  const ReferenceValue ref = EvaluateReference(this->p_.reference, 0.0);
  bool saturated = false;
  for (int k = 0; k < 1000; ++k) {
    const Command cmd = c.Step(big(rng), 10 * big(rng), ref);
    ASSERT_LE(std::fabs(cmd.u), this->p_.actuator.u_max);
    ASSERT_EQ(cmd.u, Clamp(cmd.u_cmd, this->p_.actuator.u_max));
    saturated |= std::fabs(cmd.u_cmd) > this->p_.actuator.u_max;
  }
  EXPECT_TRUE(saturated);  // the check above was exercised
}

TEST(SampledPid, LawWithLeftRectangleIntegral) {
  Params p;
  p.controller.type = ControllerType::kPid;
  p.actuator.u_max = 1e9;
  SampledController c(p);
  const ReferenceValue ref{0.1, 0.0, 0.0};
  const double ts = p.controller.sample_time;
  // e = 0.2, 0.3, -0.1 with rates 1, 2, 3: I_0 = 0, I_1 = 0.2 Ts, I_2 = 0.5 Ts.
  const double es[] = {0.2, 0.3, -0.1}, rs[] = {1, 2, 3}, is[] = {0, 0.2 * ts, 0.5 * ts};
  for (int k = 0; k < 3; ++k) {
    const Command cmd = c.Step(ref.phi_d + es[k], rs[k], ref);
    EXPECT_DOUBLE_EQ(cmd.u_cmd, -(250 * es[k] + 50 * is[k] + 140 * rs[k])) << "k = " << k;
    EXPECT_EQ(cmd.s, 0.0);
    EXPECT_EQ(cmd.f_hat, 0.0);
  }
}

TEST(SampledAismc, SurfaceStartsAtZeroAndGradientAdaptationLagsOneSample) {
  Params p;
  p.actuator.u_max = 1e9;
  p.controller.f_hat_init = 0.25;
  SampledController c(p);
  const ControllerParams& g = p.controller;
  const double ts = g.sample_time;
  const ReferenceValue ref{0.0, 0.0, 0.0};
  const Command c0 = c.Step(0.3, -0.2, ref);  // e0 = 0.3, ed0 = -0.2
  EXPECT_EQ(c0.s, 0.0);
  EXPECT_EQ(c0.f_hat, 0.25);
  // sw(0) = 0: u0 = (-k2 e0 - f_hat0 - k1 ed0) / l
  EXPECT_DOUBLE_EQ(c0.u_cmd, (-40 * 0.3 - 0.25 - 15 * -0.2) / 0.5);
  const Command c1 = c.Step(0.1, 0.4, ref);
  const double s1 = 15 * 0.1 + 0.4 + 40 * (ts * 0.3) - (-0.2 + 15 * 0.3);
  EXPECT_DOUBLE_EQ(c1.s, s1);
  EXPECT_DOUBLE_EQ(c1.f_hat, 0.25 + g.gamma * ts * 0.0);  // uses s_0 = 0
  const double sw1 = std::fabs(s1) < g.Gamma ? s1 / g.Gamma : (s1 > 0 ? 1 : -1);
  EXPECT_DOUBLE_EQ(c1.u_cmd, (-40 * 0.1 - c1.f_hat - 15 * 0.4 - 15 * sw1) / 0.5);
  const Command c2 = c.Step(0.1, 0.4, ref);
  EXPECT_DOUBLE_EQ(c2.f_hat, 0.25 + g.gamma * ts * s1);
}

TEST(SampledAismc, AlgebraicAndNoAdaptation) {
  for (Adaptation a : {Adaptation::kAlgebraic, Adaptation::kNone}) {
    Params p;
    p.controller.adaptation = a;
    SampledController c(p);
    const ReferenceValue ref{0.0, 0.0, 0.0};
    c.Step(0.3, -0.2, ref);
    const Command c1 = c.Step(0.1, 0.4, ref);
    EXPECT_EQ(c1.f_hat, a == Adaptation::kAlgebraic ? c1.s : 0.0);
  }
}

TEST(ControlLaws, HandComputedValues) {
  const ControllerParams c;  // kP 250, kI 50, kD 140, k1 15, k2 40, C 15
  // -(250 * 0.5 + 50 * 0.25 + 140 * -0.125) = -(125 + 12.5 - 17.5)
  EXPECT_EQ(PidLaw(c, 0.5, 0.25, -0.125), -120.0);
  // ed0 + k1 e0 = -0.125 + 7.5
  EXPECT_EQ(SlidingOffset(c, 0.5, -0.125), 7.375);
  // 15 * 0.5 - 0.125 + 40 * 0.25 - 1 = 7.5 - 0.125 + 10 - 1
  EXPECT_EQ(SlidingVariable(c, 0.5, -0.125, 0.25, 1.0), 16.375);
  // (-40 * 0.5 - 0.25 + 1 - 15 * -0.125 - 15 * -1) / 0.5 = -2.375 / 0.5
  EXPECT_EQ(AismcLaw(c, 0.5, 0.5, -0.125, 0.25, 1.0, -1.0), -4.75);
}

TEST(ControlLaws, SampledAndContinuousFormsComputeTheSameLaw) {
  // Sample 1 of the sampled controller and the continuous law given the same
  // errors, integral I_1 = Ts e_0, estimate f_hat_1 = f_hat_init (s_0 = 0) and
  // offset: the same numbers, bit for bit (|s_1| < Gamma: the linear branch).
  for (ControllerType type : {ControllerType::kPid, ControllerType::kAismc}) {
    Params p;
    p.controller.type = type;
    p.controller.f_hat_init = 0.25;
    p.actuator.u_max = 1e9;
    const ControllerParams& g = p.controller;
    const ReferenceValue ref{0.1, 0.2, -0.3};
    const double y0 = 0.13, r0 = 0.21, y1 = 0.12, r1 = 0.19;
    SampledController sampled(p);
    sampled.Step(y0, r0, ref);
    const Command s1 = sampled.Step(y1, r1, ref);
    const double offset = SlidingOffset(g, y0 - ref.phi_d, r0 - ref.phi_d_dot);
    const Command c1 = ContinuousCommand(p, ref, y1, r1, g.sample_time * (y0 - ref.phi_d), 0.25, offset, {0, 0});
    if (type == ControllerType::kAismc) {
      ASSERT_LT(std::fabs(s1.s), g.Gamma);
    }
    EXPECT_EQ(s1.u_cmd, c1.u_cmd);
    EXPECT_EQ(s1.s, c1.s);
    EXPECT_EQ(s1.f_hat, c1.f_hat);
  }
}

TEST(Switching, SatAndSign) {
  EXPECT_EQ(Sat(0.25, 0.5), 0.5);
  EXPECT_EQ(Sat(-0.5, 0.5), -1.0);  // |s| = Gamma is outside the layer
  EXPECT_EQ(Sat(3.0, 0.5), 1.0);
  EXPECT_EQ(Sign(0.0), 0.0);
  EXPECT_EQ(Sign(-2.0), -1.0);
  EXPECT_EQ(Clamp(31.0, 30.0), 30.0);
  EXPECT_EQ(Clamp(-31.0, 30.0), -30.0);
  EXPECT_EQ(Clamp(29.0, 30.0), 29.0);
}

TEST(ContinuousAismc, BranchesReplaceSatAndClamp) {
  Params p;
  const ReferenceValue ref{0.0, 0.0, 0.0};
  // e = 0.1, ed = 0: s = 1.5 > Gamma. On the linear branch sw = s / Gamma = 3;
  // on the +1 branch sw = 1.
  const Command lin = ContinuousCommand(p, ref, 0.1, 0.0, 0.0, 0.0, 0.0, {0, 0});
  const Command sat = ContinuousCommand(p, ref, 0.1, 0.0, 0.0, 0.0, 0.0, {0, 1});
  EXPECT_DOUBLE_EQ(lin.u_cmd, (-40 * 0.1 - 15 * 3.0) / 0.5);
  EXPECT_DOUBLE_EQ(sat.u_cmd, (-40 * 0.1 - 15 * 1.0) / 0.5);
  const Command clamped = ContinuousCommand(p, ref, 0.1, 0.0, 0.0, 0.0, 0.0, {-1, 1});
  EXPECT_EQ(clamped.u, -p.actuator.u_max);
}

}  // namespace
}  // namespace tra
