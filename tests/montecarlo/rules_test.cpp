// The decisions the report states in words, on constructed summaries whose
// answer is known.
#include "montecarlo/rules.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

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
  EXPECT_EQ(r[1].value, 0.45);
  // Rank ranges: b and d tie for ranks 1-2, e and a for 3-4; c is not ranked.
  EXPECT_EQ(r[0].rank.lo, 1);
  EXPECT_EQ(r[0].rank.hi, 2);
  EXPECT_EQ(r[1].rank.lo, 1);
  EXPECT_EQ(r[1].rank.hi, 2);
  EXPECT_EQ(r[2].rank.lo, 3);
  EXPECT_EQ(r[3].rank.hi, 4);
  EXPECT_EQ(r[4].rank.lo, 0);
}

// A ranking where a wide interval overlaps two that separate from each other:
// a [0.50, 0.70], b [0.35, 0.45], c [0.30, 0.65] (estimates 0.6, 0.4, 0.35).
// By neighbours alone "a > b ~ c" would say a is above c; the rank ranges
// say a is 1-2, b 2-3, c 1-3: a and c are not separated.
TEST(Rules, AWideIntervalTiesWithInputsItIsNotNextTo) {
  SobolMetricSummary ix;
  ix.n = 1000;
  const struct {
    const char* input;
    double first, lo, hi;
  } given[] = {{"a", 0.6, 0.50, 0.70}, {"b", 0.4, 0.35, 0.45}, {"c", 0.35, 0.30, 0.65}};
  for (const auto& g : given) {
    ix.first.set(g.input, g.first);
    ix.first_ci95.push_back({g.input, Interval{g.lo, g.hi}});
  }
  const std::vector<RankedInput> r = RankByFirstOrder(ix);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].input, "a");
  EXPECT_TRUE(r[0].above_next);
  EXPECT_EQ(r[0].rank.lo, 1);
  EXPECT_EQ(r[0].rank.hi, 2);
  EXPECT_EQ(r[1].rank.lo, 2);
  EXPECT_EQ(r[1].rank.hi, 3);
  EXPECT_EQ(r[2].input, "c");
  EXPECT_EQ(r[2].rank.lo, 1);
  EXPECT_EQ(r[2].rank.hi, 3);
  // b [0.35, 0.45] and c [0.30, 0.65]: widths 0.05 + 0.30 over a gap of 0.05: N = 1000 * 7^2.
  EXPECT_NEAR(r[1].separating_n, 49000, 1e-6);
  EXPECT_LE(r[0].separating_n, 1000);
  EXPECT_TRUE(std::isnan(r[2].separating_n));
}

std::vector<RankedInput> Ranked(const std::vector<std::tuple<const char*, double, double, double>>& given) {
  SobolMetricSummary ix;
  ix.n = 100;
  for (const auto& [input, value, lo, hi] : given) {
    ix.total.set(input, value);
    ix.total_ci95.push_back({input, Interval{lo, hi}});
  }
  return RankByTotalIndex(ix);
}

// At twice N: an order resolved at N and kept by the estimates holds; one
// whose estimates swap moved; a pair tied at N and resolved at 2N is named.
TEST(Rules, TheRankingAtTwiceNHoldsOrMoved) {
  const auto at_n = Ranked({{"a", 0.6, 0.5, 0.7}, {"b", 0.3, 0.2, 0.4}, {"c", 0.25, 0.1, 0.45}});
  // a above b and c at N (resolved); b, c tied.
  const auto kept = Ranked({{"a", 0.55, 0.5, 0.6}, {"b", 0.35, 0.3, 0.4}, {"c", 0.2, 0.15, 0.25}});
  RankingChange change = CompareRankings(at_n, kept);
  EXPECT_TRUE(change.holds);
  EXPECT_TRUE(change.reversed.empty());
  ASSERT_EQ(change.resolved.size(), 1u);
  EXPECT_EQ(change.resolved[0], std::make_pair(std::string("b"), std::string("c")));

  // Tied pairs may swap without moving the ranking: b and c swap, not resolved at N.
  const auto swapped_tie = Ranked({{"a", 0.6, 0.5, 0.7}, {"b", 0.25, 0.1, 0.4}, {"c", 0.3, 0.15, 0.45}});
  EXPECT_TRUE(CompareRankings(at_n, swapped_tie).holds);

  // a was resolved above b; at 2N b's estimate is larger: moved, even though the intervals now overlap.
  const auto reversed = Ranked({{"a", 0.40, 0.3, 0.5}, {"b", 0.42, 0.35, 0.5}, {"c", 0.2, 0.1, 0.3}});
  change = CompareRankings(at_n, reversed);
  EXPECT_FALSE(change.holds);
  ASSERT_EQ(change.reversed.size(), 1u);
  EXPECT_EQ(change.reversed[0], std::make_pair(std::string("a"), std::string("b")));

  // An input without a finite interval at 2N is left out of the comparison.
  const auto missing = Ranked({{"a", kNaN, kNaN, kNaN}, {"b", 0.3, 0.2, 0.4}, {"c", 0.25, 0.1, 0.45}});
  EXPECT_TRUE(CompareRankings(at_n, missing).holds);
}

// The remarks on first-order indices: an interval wholly below 0, or the two
// estimators' intervals apart; none without the second estimator.
TEST(Rules, FirstOrderRemarksNameANegativeIndexAndADisagreement) {
  SobolMetricSummary ix;
  const struct {
    const char* input;
    double s, s_lo, s_hi, j, j_lo, j_hi;
  } given[] = {{"fine", 0.2, 0.1, 0.3, 0.22, 0.12, 0.32},
               {"noise", -0.01, -0.05, 0.03, 0.0, -0.02, 0.02},
               {"negative", -0.05, -0.1, -0.002, 0.01, -0.03, 0.05},
               {"apart", 0.3, 0.25, 0.35, 0.1, 0.05, 0.2}};
  for (const auto& g : given) {
    ix.first.set(g.input, g.s);
    ix.first_ci95.push_back({g.input, Interval{g.s_lo, g.s_hi}});
  }
  EXPECT_TRUE(FirstOrderRemarks(ix).empty());
  for (const auto& g : given) {
    ix.first_jansen.set(g.input, g.j);
    ix.first_jansen_ci95.push_back({g.input, Interval{g.j_lo, g.j_hi}});
  }
  const std::vector<FirstOrderRemark> r = FirstOrderRemarks(ix);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].input, "negative");
  EXPECT_TRUE(r[0].negative);
  EXPECT_FALSE(r[0].disagree);
  EXPECT_EQ(r[0].saltelli, -0.05);
  EXPECT_EQ(r[0].jansen, 0.01);
  EXPECT_EQ(r[1].input, "apart");
  EXPECT_FALSE(r[1].negative);
  EXPECT_TRUE(r[1].disagree);
  EXPECT_EQ(r[1].jansen_ci95.hi, 0.2);
}

// The largest value found at the larger budget: the move in the metric's unit
// and in %, holding within 1 %.
TEST(Rules, TheWorstCaseAtTwiceTheBudgetHoldsWithinOnePercent) {
  WorstChange c = CompareWorst(50.0, 50.4);
  EXPECT_NEAR(c.moved, 0.4, 1e-12);
  EXPECT_NEAR(c.moved_pct, 0.8, 1e-12);
  EXPECT_TRUE(c.holds);
  c = CompareWorst(50.0, 49.4);  // a smaller value found (the search is not monotone in its budget)
  EXPECT_NEAR(c.moved_pct, -1.2, 1e-12);
  EXPECT_FALSE(c.holds);
  c = CompareWorst(50.0, 51.0);
  EXPECT_NEAR(c.moved_pct, 2.0, 1e-12);
  EXPECT_FALSE(c.holds);
  EXPECT_TRUE(CompareWorst(50.0, 50.5).holds);  // exactly 1 %
  EXPECT_FALSE(CompareWorst(50.0, kNaN).holds);
}

}  // namespace
}  // namespace tra::montecarlo
