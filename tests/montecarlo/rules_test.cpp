// The decisions the report states in words, on constructed summaries whose
// answer is known.
#include "montecarlo/rules.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tra::montecarlo {
namespace {

Study ThreeInputs() {
  Study s;
  for (const char* option : {"mass.m", "mass.J_m", "actuator.u_max"}) {
    UncertainInput input;
    input.option = option;
    s.inputs.push_back(input);
  }
  return s;
}

TEST(Rules, TheStrongestInputHasTheLargestAbsoluteRho) {
  const Study study = ThreeInputs();
  ControllerSummary c;
  c.spearman[kRmseDeg].set("mass.m", 0.3);
  c.spearman[kRmseDeg].set("mass.J_m", -0.7);  // the sign does not matter
  c.spearman[kRmseDeg].set("actuator.u_max", 0.69);
  EXPECT_EQ(StrongestInput(study, c, kRmseDeg), 1);
  EXPECT_EQ(InputIndex(study, "actuator.u_max"), 2);
  EXPECT_EQ(InputIndex(study, "sim.t_end"), -1);
  ControllerSummary missing;  // no finite rho (e.g. a constant metric): no input
  missing.spearman[kRmseDeg].set("mass.m", kNaN);
  EXPECT_EQ(StrongestInput(study, missing, kRmseDeg), -1);
  ControllerSummary tie;  // the first of equal ones
  tie.spearman[kEffort].set("mass.J_m", 0.5);
  tie.spearman[kEffort].set("actuator.u_max", -0.5);
  EXPECT_EQ(StrongestInput(study, tie, kEffort), 1);
}

TEST(Rules, WhichControllerLosesControlMoreOftenCountsTheSamplesOnlyOneLoses) {
  PairSummary p;
  p.lost_control = {100, 2, 3, 895};  // both, only baseline, only other, neither
  EXPECT_TRUE(OtherLosesControlMoreOften(p));
  p.lost_control = {0, 3, 3, 994};
  EXPECT_FALSE(OtherLosesControlMoreOften(p));
  p.lost_control = {500, 4, 1, 495};  // many lost by both: says nothing about which is worse
  EXPECT_FALSE(OtherLosesControlMoreOften(p));
}

TEST(Rules, TheEffortClaimIsContradictedBelowHalfTheSamples) {
  PairSummary p;
  p.metrics[kEffort].fraction_other_better = 0.4999;
  EXPECT_TRUE(LessEffortClaimContradicted(p));
  p.metrics[kEffort].fraction_other_better = 0.5;
  EXPECT_FALSE(LessEffortClaimContradicted(p));
  p.metrics[kEffort].fraction_other_better = kNaN;  // no paired sample: nothing contradicted
  EXPECT_FALSE(LessEffortClaimContradicted(p));
}

TEST(Rules, TheNominalRunFailsAClauseItViolatesOrWhenItDidNotComplete) {
  const Requirement r = ParseRequirements("rmse_deg > 3").front();
  Outcome o;
  o.status = Status::kOk;
  o.metrics[kRmseDeg] = 2.59;
  EXPECT_FALSE(NominalFails(o, r));
  o.metrics[kRmseDeg] = 3.0001;
  EXPECT_TRUE(NominalFails(o, r));
  o.status = Status::kSolverFailure;
  o.metrics[kRmseDeg] = 1;
  EXPECT_TRUE(NominalFails(o, r));
}

TEST(Rules, AuthorityRatioAndItsBins) {
  Params p;  // the paper's plant: l_max 0.5, m 3, g 9.81, J_m = J_b 1.25, l 0.5, u_max 30
  p.mass.l_max = 0.5;
  p.mass.m = 3;
  p.plant.g = 9.81;
  p.mass.J_m = 1.25;
  p.plant.l = 0.5;
  p.actuator.u_max = 30;
  EXPECT_NEAR(AuthorityRatio(p), 0.5 * 3 * 9.81 / (1.25 * 0.5 * 30), 1e-15);  // 0.7848
  EXPECT_EQ(AuthorityBin(0.7848), 0u);
  EXPECT_EQ(AuthorityBin(0.8), 1u);
  EXPECT_EQ(AuthorityBin(0.9999), 1u);
  EXPECT_EQ(AuthorityBin(1.0), 2u);
  EXPECT_EQ(AuthorityBin(1.2), 3u);
  EXPECT_EQ(AuthorityBin(17.0), 3u);
  EXPECT_EQ(AuthorityBinLabel(0), "R < 0.80");
  EXPECT_EQ(AuthorityBinLabel(1), "0.80 <= R < 1.0");
  EXPECT_EQ(AuthorityBinLabel(3), "R >= 1.2");
}

}  // namespace
}  // namespace tra::montecarlo
