// The decisions of the optimisation report, fed constructed results: the
// answer to the paper's claim from rows of the comparison at equal effort
// (one front ahead everywhere by more or less than the 5 % that counts, the
// fronts crossing), the interpolation along a front, and the gain set to take
// from held-out comparisons whose answer is known.
#include "optimize/findings.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

namespace tra::optimize {
namespace {

// Rows at costs 1, 2, ... with PID RMSE = ratio[i] x AISMC RMSE (AISMC RMSE 1).
std::vector<EqualCostRow> Rows(const std::vector<double>& ratio) {
  std::vector<EqualCostRow> rows;
  for (size_t i = 0; i < ratio.size(); ++i) rows.push_back({double(i + 1), ratio[i], 1.0});
  return rows;
}

TEST(DecideClaim, NoRowsNoVerdict) {
  const ClaimDecision d = DecideClaim({});
  EXPECT_EQ(d.shape, FrontShape::kNoOverlap);
  EXPECT_EQ(d.verdict, ClaimVerdict::kNone);
}

// AISMC ahead everywhere: its advantage is 1 - 1/ratio of the PID's RMSE.
TEST(DecideClaim, OneFrontAheadEverywhereCountsOnlyFromFivePerCent) {
  {
    const ClaimDecision d = DecideClaim(Rows({1.02, 1.25, 1.10}));
    EXPECT_EQ(d.shape, FrontShape::kAismcAhead);
    EXPECT_EQ(d.verdict, ClaimVerdict::kYes);
    EXPECT_NEAR(d.lead_lo, 100 * (1 - 1 / 1.02), 1e-12);
    EXPECT_NEAR(d.lead_hi, 20.0, 1e-12);  // 1 - 1/1.25
  }
  {
    const ClaimDecision d = DecideClaim(Rows({1.01, 1.04}));  // at most 3.8 %
    EXPECT_EQ(d.shape, FrontShape::kAismcAhead);
    EXPECT_EQ(d.verdict, ClaimVerdict::kNotMaterial);
  }
  // Either side of 5 % of the PID's RMSE (ratio 1 / 0.95).
  EXPECT_EQ(DecideClaim(Rows({1.01, 1 / 0.9499})).verdict, ClaimVerdict::kYes);
  EXPECT_EQ(DecideClaim(Rows({1.01, 1 / 0.9501})).verdict, ClaimVerdict::kNotMaterial);
  {
    const ClaimDecision d = DecideClaim(Rows({0.9, 0.99}));  // the PID 1 % to 10 % of the AISMC's RMSE lower
    EXPECT_EQ(d.shape, FrontShape::kPidAhead);
    EXPECT_EQ(d.verdict, ClaimVerdict::kNo);
    EXPECT_NEAR(d.lead_lo, 1.0, 1e-12);
    EXPECT_NEAR(d.lead_hi, 10.0, 1e-12);
  }
  EXPECT_EQ(DecideClaim(Rows({0.99, 0.97})).verdict, ClaimVerdict::kNotMaterial);
}

TEST(DecideClaim, CrossingFrontsByWhoseAdvantageIsMaterial) {
  EXPECT_EQ(DecideClaim(Rows({1.02, 0.98})).verdict, ClaimVerdict::kNotMaterial);
  EXPECT_EQ(DecideClaim(Rows({1.02, 0.90})).verdict, ClaimVerdict::kNo);
  EXPECT_EQ(DecideClaim(Rows({1.20, 0.98})).verdict, ClaimVerdict::kMostlyYes);
  EXPECT_EQ(DecideClaim(Rows({1.20, 0.90})).verdict, ClaimVerdict::kDepends);
  const ClaimDecision d = DecideClaim(Rows({1.2, 1.005, 0.9}));
  EXPECT_EQ(d.shape, FrontShape::kCrossing);
  EXPECT_EQ(d.q.n, 3);
  EXPECT_EQ(d.q.close, 1);
  EXPECT_EQ(d.q.e_smc_best, 1.0);
  EXPECT_EQ(d.q.e_pid_best, 3.0);
  // A tie at every effort is no front ahead: crossing, and nothing material.
  EXPECT_EQ(DecideClaim(Rows({1.0, 1.0})).shape, FrontShape::kCrossing);
  EXPECT_EQ(DecideClaim(Rows({1.0, 1.0})).verdict, ClaimVerdict::kNotMaterial);
}

FrontPointDoc Point(double effort, double rmse, bool feasible = true, bool dominated = false) {
  FrontPointDoc p;
  p.effort = effort;
  p.rmse_deg = rmse;
  p.feasible = feasible;
  p.dominated = dominated;
  return p;
}

TEST(FrontFindings, InterpolationLeastRmseAndCheapestUseTheFeasibleFront) {
  FrontDoc f;
  f.points = {Point(1, 4), Point(3, 2), Point(2, 1, false), Point(2.5, 3.5, true, true)};
  EXPECT_DOUBLE_EQ(FrontRmseAt(f, 2), 3.0);  // halfway from (1, 4) to (3, 2); the infeasible point is skipped
  EXPECT_TRUE(std::isnan(FrontRmseAt(f, 0.5)));
  EXPECT_TRUE(std::isnan(FrontRmseAt(f, 3.5)));
  ASSERT_NE(LeastRmsePoint(f), nullptr);
  EXPECT_EQ(LeastRmsePoint(f)->effort, 3);
  EXPECT_EQ(CheapestWithin(f, 3.6), 2.5);  // a dominated but feasible point of the sweep counts
  EXPECT_EQ(CheapestWithin(f, 0.5), HUGE_VAL);
}

GainSetRow Row(const std::string& set, const std::string& controller, double p50, double tv, double fail = 0.05) {
  GainSetRow r;
  r.set = set;
  r.controller = controller;
  r.m.rmse_p50 = p50;
  r.m.tv_mean = tv;
  r.m.fail_probability = fail;
  return r;
}

PairedComparison Paired(double lo, double hi, long fail_only_set = 0, long fail_only_base = 0) {
  PairedComparison p;
  p.pairs = 100;
  p.mean_diff = (lo + hi) / 2;
  p.lo = lo;
  p.hi = hi;
  p.fail_only_set = fail_only_set;
  p.fail_only_base = fail_only_base;
  p.runs = 100;
  p.loss = LossOfControlNonInferiority(fail_only_set, fail_only_base, p.runs);
  return p;
}

HeldOutComparison Comparison(const std::vector<std::pair<std::string, PairedComparison>>& pid_sets) {
  HeldOutComparison c;
  c.baseline = "paper";
  c.baseline_title = "paper's gains";
  for (const auto& [title, p] : pid_sets) c.sets.push_back({title, title, {{"pid", p}}, {}});
  return c;
}

TEST(PickGainSet, TheQualifyingSetOfLeastMedianRmseElseTheBaseline) {
  const std::vector<GainSetRow> rows = {Row("paper's gains", "pid", 2.0, 100), Row("a", "pid", 1.5, 120),
                                        Row("b", "pid", 1.2, 150), Row("c", "pid", 1.0, 90),
                                        Row("d", "pid", 0.9, 250), Row("e", "pid", 0.8, 100)};
  // a and b qualify, c's interval straddles zero, d chatters (2.5 x), e loses control in 9 runs the baseline holds.
  const HeldOutComparison c = Comparison({{"a", Paired(-0.6, -0.4)},
                                          {"b", Paired(-0.9, -0.7)},
                                          {"c", Paired(-0.5, 0.1)},
                                          {"d", Paired(-1.1, -0.9)},
                                          {"e", Paired(-1.2, -1.0, 9, 0)}});
  const GainPick pick = PickGainSet("pid", rows, &c);
  ASSERT_NE(pick.baseline, nullptr);
  EXPECT_EQ(pick.baseline->set, "paper's gains");
  ASSERT_NE(pick.taken, nullptr);
  EXPECT_EQ(pick.taken->set, "b");
  ASSERT_NE(pick.paired, nullptr);
  EXPECT_EQ(pick.paired->lo, -0.9);
  ASSERT_EQ(pick.refused.size(), 3u);
  EXPECT_EQ(pick.refused[0].row->set, "c");
  EXPECT_EQ(pick.refused[0].why, GainPick::Why::kRmse);
  EXPECT_EQ(pick.refused[1].row->set, "d");
  EXPECT_EQ(pick.refused[1].why, GainPick::Why::kChatter);
  EXPECT_EQ(pick.refused[2].row->set, "e");
  EXPECT_EQ(pick.refused[2].why, GainPick::Why::kLossOfControl);

  // Nothing qualifies: the baseline, with no comparison of its own.
  const HeldOutComparison only_c = Comparison({{"c", Paired(-0.5, 0.1)}});
  const GainPick none = PickGainSet("pid", rows, &only_c);
  EXPECT_EQ(none.taken, none.baseline);
  EXPECT_EQ(none.paired, nullptr);
}

TEST(PickGainSet, WithoutAComparisonTheLeastLossOfControlThenTheLeastMedianRmse) {
  const std::vector<GainSetRow> rows = {Row("x", "aismc", 1.0, 1, 0.05), Row("y", "aismc", 2.0, 1, 0.02),
                                        Row("z", "aismc", 1.5, 1, 0.02), Row("w", "pid", 0.1, 1, 0.0)};
  const GainPick pick = PickGainSet("aismc", rows, nullptr);
  EXPECT_EQ(pick.baseline, nullptr);
  ASSERT_NE(pick.taken, nullptr);
  EXPECT_EQ(pick.taken->set, "z");
  EXPECT_EQ(PickGainSet("none", rows, nullptr).taken, nullptr);
}

// The gain set taken is traced to the optimisation whose gains it ran with, and a loop that is
// conditionally stable where the start's is not is said; an unconditionally stable one, or one
// whose start is conditionally stable too, gives no warning.
TEST(ConditionalStability, TheTakenSetIsTracedAndFlagged) {
  OptimizeResultDoc pid;
  pid.controller = "pid";
  pid.best_gains = {{"kP", 243.36993990011817}, {"kI", 639.9600510944312}, {"kD", 30.16992086562393}};
  MarginsDoc start, best;
  start.scenario = best.scenario = "case1";
  best.conditionally_stable = true;
  best.effectiveness_lower = 0.167;
  best.lower_gain_margin_db = -15.6;
  pid.start_margins = {start};
  pid.best_margins = {best};
  OptimizeResultDoc other = pid;
  other.best_gains["kP"] = 250;
  const std::vector<std::pair<std::string, OptimizeResultDoc>> optimized = {{"a", other}, {"b", pid}};
  GainSetRow row;
  row.controller = "pid";
  row.gains = {{"kP", 243.36993990011817}, {"kI", 639.9600510944312}, {"kD", 30.16992086562393}, {"k1", 15}};
  const OptimizeResultDoc* found = ResultOfGainSet(row, optimized);
  ASSERT_EQ(found, &optimized[1].second);
  EXPECT_EQ(ConditionalStabilityWarning(*found),
            "conditionally stable in case1 (stable only for actuator effectiveness above 0.167, lower gain margin "
            "-15.6 dB), where the start is not");
  row.gains["kD"] = 30;  // the paper's gains, say: no optimisation ran them
  EXPECT_EQ(ResultOfGainSet(row, optimized), nullptr);
  row.controller = "aismc";
  row.gains["kD"] = 30.16992086562393;
  EXPECT_EQ(ResultOfGainSet(row, optimized), nullptr);
  pid.start_margins[0].conditionally_stable = true;
  EXPECT_EQ(ConditionalStabilityWarning(pid), "");
  pid.start_margins[0].conditionally_stable = false;
  pid.best_margins[0].conditionally_stable = false;
  EXPECT_EQ(ConditionalStabilityWarning(pid), "");
}

// A design and the same design at twice its budget: matched by everything but the evaluation limits
// (doubled in every stage), J's relative change deciding "holds" at 1 %, the gain that moved most named.
OptimizeResultDoc Design(double j, double k1, double k2, long max_evals, long polish, const std::string& key = "d") {
  OptimizeResultDoc r;
  r.controller = "aismc";
  r.best_J = j;
  r.best_gains = {{"k1", k1}, {"k2", k2}};
  r.plan.max_evals = max_evals;
  r.plan.polish_max_evals = polish;
  r.design_key = key;
  return r;
}

TEST(BudgetCheck, TheDoubledDesignDecidesWhetherTheResultHolds) {
  std::vector<std::pair<std::string, OptimizeResultDoc>> optimized = {
      {"a", Design(1.0, 10, 40, 40, 80)},
      {"a_double", Design(0.995, 10.5, 20, 80, 160)},   // J -0.5 %: holds; k2 -50 %, k1 +5 %
      {"b", Design(2.0, 1, 1, 40, 80, "other")},
      {"b_double", Design(1.9, 1, 1, 80, 160, "other")},  // J -5 %: moves
      {"c", Design(3.0, 1, 1, 40, 80, "third")},
      {"c_more", Design(2.0, 1, 1, 80, 80, "third")}};    // the polish not doubled: not a budget check
  const auto a = BudgetCheckOf(optimized[0].second, optimized);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->dir, "a_double");
  EXPECT_EQ(a->doubled, &optimized[1].second);
  EXPECT_NEAR(a->change_pct, -0.5, 1e-9);
  EXPECT_EQ(a->gain, "k2");
  EXPECT_NEAR(a->gain_change_pct, -50, 1e-9);
  EXPECT_TRUE(a->holds);
  const auto b = BudgetCheckOf(optimized[2].second, optimized);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->dir, "b_double");
  EXPECT_NEAR(b->change_pct, -5, 1e-9);
  EXPECT_FALSE(b->holds);
  EXPECT_FALSE(BudgetCheckOf(optimized[4].second, optimized));
  EXPECT_FALSE(BudgetCheckOf(optimized[1].second, optimized)) << "no design at four times the budget";
  EXPECT_TRUE(IsDoubledBudget(optimized[1].second, optimized));
  EXPECT_FALSE(IsDoubledBudget(optimized[0].second, optimized));
  EXPECT_FALSE(IsDoubledBudget(optimized[5].second, optimized));
}

// The design key of result.json: the same design searched with other limits has the same key; another
// objective weight, start or scenario seed does not.
TEST(BudgetCheck, TheDesignKeyIgnoresOnlyTheBudget) {
  std::ifstream in(std::string(TRA_SOURCE_DIR) + "/reports/optimisation/pid/result.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const std::string key = j.get<OptimizeResultDoc>().design_key;
  nlohmann::json more = j;
  more["plan"]["main"]["max_evals"] = 80;
  more["plan"]["polish"]["max_evals"] = 160;
  more["best"]["J"] = 0.1;
  more["objective"]["normalizers"] = nlohmann::json::array();
  EXPECT_EQ(more.get<OptimizeResultDoc>().design_key, key);
  nlohmann::json weight = j;
  weight["objective"]["w_tv"] = 0.2;
  EXPECT_NE(weight.get<OptimizeResultDoc>().design_key, key);
  nlohmann::json seeds = j;
  seeds["scenarios"][0]["seeds"] = {1, 2};
  EXPECT_NE(seeds.get<OptimizeResultDoc>().design_key, key);
  nlohmann::json tol = j;
  tol["plan"]["main"]["xtol_rel"] = 1e-4;
  EXPECT_NE(tol.get<OptimizeResultDoc>().design_key, key);
}

}  // namespace
}  // namespace tra::optimize
