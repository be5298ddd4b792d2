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

// The ranking by total index: largest first, a NaN last, and the order of two
// neighbours resolved only where their intervals do not overlap.
TEST(Rules, InputsRankByTotalIndexWithTheirIntervals) {
  SobolMetricSummary ix;
  const struct {
    const char* input;
    double total, lo, hi;
  } given[] = {{"a", 0.10, 0.05, 0.15}, {"b", 0.60, 0.50, 0.70}, {"c", kNaN, kNaN, kNaN}, {"d", 0.45, 0.30, 0.55},
               {"e", 0.12, 0.08, 0.20}};
  for (const auto& g : given) {
    ix.total.set(g.input, g.total);
    ix.total_ci95.push_back({g.input, Interval{g.lo, g.hi}});
  }
  const std::vector<RankedInput> r = RankByTotalIndex(ix);
  ASSERT_EQ(r.size(), 5u);
  const char* order[] = {"b", "d", "e", "a", "c"};
  for (size_t i = 0; i < 5; ++i) EXPECT_EQ(r[i].input, order[i]) << i;
  EXPECT_FALSE(r[0].above_next);  // b [0.50, 0.70] overlaps d [0.30, 0.55]
  EXPECT_TRUE(r[1].above_next);   // d [0.30, 0.55] above e [0.08, 0.20]
  EXPECT_FALSE(r[2].above_next);  // e [0.08, 0.20] overlaps a [0.05, 0.15]
  EXPECT_FALSE(r[4].above_next);
  EXPECT_EQ(r[1].ci95.lo, 0.30);
  EXPECT_EQ(r[1].total, 0.45);
}

}  // namespace
}  // namespace tra::montecarlo
