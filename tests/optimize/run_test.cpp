// Thread-count invariance of whole optimisations on real (shortened)
// simulations: 1 and 2 threads give bit-identical histories, J and gains,
// for a deterministic and a stochastic (seeded) algorithm.
#include "optimize/run.hpp"

#include <gtest/gtest.h>

#include "model/options.hpp"
#include "optimize/setup.hpp"
#include "synthetic.hpp"

#ifndef TRA_SOURCE_DIR
#define TRA_SOURCE_DIR "."
#endif

namespace tra::optimize {
namespace {

OptimizationOutcome RunWith(int threads, const std::string& algorithm) {
  Setup s;
  s.options.seeds = 2;
  s.options.params = {"k1", "k2", "C", "Gamma"};
  s.options.algorithm = algorithm;
  s.options.max_evals = 14;
  s.options.polish_max_evals = 8;
  s.scenario_files = {TRA_SOURCE_DIR "/studies/case1.ini", TRA_SOURCE_DIR "/studies/case2.ini"};
  s.model_overrides = {{"sim.t_end", "0.6"}};
  const Problem problem = LoadProblem(s);
  const ObjectiveSpec spec = MakeObjectiveSpec(s.options, problem);
  const DriverPlan plan = PlanStages(s.options, false);
  return RunOptimization(problem, spec, plan, threads);
}

void ExpectIdentical(const OptimizationOutcome& a, const OptimizationOutcome& b) {
  ASSERT_EQ(a.history.size(), b.history.size());
  for (size_t i = 0; i < a.history.size(); ++i) {
    EXPECT_EQ(a.history[i].x, b.history[i].x) << "evaluation " << i;
    EXPECT_EQ(FormatDouble(a.history[i].J), FormatDouble(b.history[i].J)) << "evaluation " << i;
    ASSERT_EQ(a.history[i].samples.size(), b.history[i].samples.size());
    for (size_t k = 0; k < a.history[i].samples.size(); ++k)
      EXPECT_EQ(a.history[i].samples[k].metrics.tv_u, b.history[i].samples[k].metrics.tv_u);
  }
  EXPECT_EQ(a.best, b.best);
  EXPECT_EQ(a.best_evaluation().x, b.best_evaluation().x);
  EXPECT_EQ(a.best_evaluation().J, b.best_evaluation().J);
}

TEST(ThreadCount, OneAndTwoThreadsGiveBitIdenticalResults) {
  const OptimizationOutcome one = RunWith(1, "LN_BOBYQA");
  const OptimizationOutcome two = RunWith(2, "LN_BOBYQA");
  EXPECT_EQ(one.threads, 1);
  EXPECT_EQ(two.threads, 2);
  ExpectIdentical(one, two);
  EXPECT_LT(one.best_evaluation().J, one.start().J) << "it does optimise";
}

TEST(ThreadCount, AStochasticAlgorithmIsSeededAndThreadIndependent) {
  const OptimizationOutcome one = RunWith(1, "GN_CRS2_LM");
  const OptimizationOutcome two = RunWith(2, "GN_CRS2_LM");
  ExpectIdentical(one, two);
  ASSERT_EQ(one.stages.size(), 2u);
  EXPECT_EQ(one.stages[1].phase, "polish");
}

// The bowl's minimiser is k1 = 3; with k1's upper bound at 2 the best gain
// sits on it, is flagged, and optimize.widen_bounds = 2 moves the bound to 4,
// where the re-run finds the interior minimiser (no flag left).
TEST(WidenBounds, ABoundTheBestGainIsAtMovesOutAndTheRerunFindsTheInteriorMinimum) {
  Problem problem = testing::TwoGainProblem();
  problem.upper[0] = 2.0;
  problem.start = {1.0, 5.0};
  OptimizeOptions o;
  o.xtol_rel = 1e-8;
  const ObjectiveSpec spec = MakeObjectiveSpec(o, problem);
  DriverPlan plan = PlanStages(o, false);
  const OptimizationOutcome plain = RunOptimization(problem, spec, plan, 1, {}, testing::Bowl(problem));
  EXPECT_NEAR(plain.best_evaluation().x[0], 2.0, 1e-9);
  ASSERT_EQ(plain.at_bound.size(), 2u);
  EXPECT_EQ(plain.at_bound[0], BoundSide::kUpper);
  EXPECT_EQ(plain.at_bound[1], BoundSide::kNone);
  EXPECT_TRUE(plain.widened.empty()) << "widen_bounds = 1 is off";

  o.widen_bounds = 2;
  plan = PlanStages(o, false);
  const OptimizationOutcome wide = RunOptimization(problem, spec, plan, 1, {}, testing::Bowl(problem));
  ASSERT_EQ(wide.widened.size(), 1u);
  EXPECT_EQ(wide.widened[0].gain, "k1");
  EXPECT_EQ(wide.widened[0].side, BoundSide::kUpper);
  EXPECT_EQ(wide.widened[0].from, 2.0);
  EXPECT_EQ(wide.widened[0].to, 4.0);
  EXPECT_EQ(wide.upper[0], 4.0);
  EXPECT_NEAR(wide.best_evaluation().x[0], 3.0, 1e-4);
  EXPECT_EQ(wide.at_bound[0], BoundSide::kNone);
  EXPECT_EQ(wide.stages.back().phase, "widen1 main");
  EXPECT_LT(wide.best_evaluation().J, plain.best_evaluation().J);
}

TEST(WidenBounds, ALowerBoundOfZeroCannotMoveAndIsNoted) {
  Problem problem = testing::TwoGainProblem();
  problem.lower[0] = 0.0;
  OptimizationOutcome out;
  DriverPlan plan;
  plan.widen_factor = 2;
  EXPECT_FALSE(WidenBounds(problem, {0.0, 5.0}, plan, 1, out));
  ASSERT_EQ(out.unwidenable.size(), 1u);
  EXPECT_NE(out.unwidenable[0].find("k1: lower bound 0 cannot move"), std::string::npos) << out.unwidenable[0];
  EXPECT_EQ(problem.lower[0], 0.0);
}

TEST(Chattering, TheRatioOfTheMeanTvAndItsWarning) {
  Evaluation start, best;
  start.samples.resize(2);
  best.samples.resize(2);
  for (auto* e : {&start, &best})
    for (auto& s : e->samples) s.status = Status::kOk;
  start.samples[0].metrics.tv_u = 10;
  start.samples[1].metrics.tv_u = 30;  // mean 20
  best.samples[0].metrics.tv_u = 50;
  best.samples[1].metrics.tv_u = 70;  // mean 60: 3 times
  EXPECT_DOUBLE_EQ(ChatteringOf(start, best, 2.0).tv_ratio, 3.0);
  EXPECT_TRUE(ChatteringOf(start, best, 2.0).warning);
  EXPECT_FALSE(ChatteringOf(start, best, 3.5).warning);
}

TEST(BoundFlags, AtNearOrNoneWithinTheToleranceOfTheRange) {
  const std::vector<double> lo = {0.0, 0.001, 1.0}, hi = {2000.0, 10.0, 3.0};
  const auto at = AtBounds(lo, hi, {2000.0, 0.002367, 2.0}, 0.01);
  EXPECT_EQ(at[0], BoundSide::kUpper);
  EXPECT_EQ(at[1], BoundSide::kLower) << "0.0014 above the bound, 1 % of the range is 0.1";
  EXPECT_EQ(at[2], BoundSide::kNone);
  EXPECT_EQ(AtBounds(lo, hi, {1979.0, 0.2, 2.0}, 0.01)[0], BoundSide::kNone) << "21 from the bound, 1 % is 20";
  EXPECT_EQ(BoundFlagText(at[0], 2000.0, 0.0, 2000.0), "at upper bound");
  EXPECT_EQ(BoundFlagText(at[1], 0.002367, 0.001, 10.0), "near lower bound");
  EXPECT_EQ(BoundFlagText(BoundSide::kNone, 2.0, 1.0, 3.0), "");
}

// Two wells in k1, near 2 and near 8 (the deeper: -0.05 k1), one in k2 at 7:
// rmse = 1 + (k1 - 2)^2 (k1 - 8)^2 / 100 + (k2 - 7)^2 / 4 - 0.05 k1.
SampleFunction TwoWells() {
  return [](const std::vector<double>& x, long, int) {
    SampleOutcome o;
    o.status = Status::kOk;
    const double a = x[0] - 2, b = x[0] - 8;
    o.metrics.rmse_rad = 1 + a * a * b * b / 100 + (x[1] - 7) * (x[1] - 7) / 4 - 0.05 * x[0];
    o.metrics.effort = o.metrics.tv_u = o.metrics.max_abs_u = 1;
    o.metrics.saturated_fraction = 0;
    return o;
  };
}

TEST(MultiStart, SobolStartsFindBothWellsAndThePolishKeepsTheDeeper) {
  Problem problem = testing::TwoGainProblem(1);
  problem.start = {1.0, 5.0};
  OptimizeOptions o;
  o.w_tv = 0;
  const ObjectiveSpec spec = MakeObjectiveSpec(o, problem);
  const OptimizationOutcome one = RunOptimization(problem, spec, PlanStages(o, false), 1, {}, TwoWells());
  EXPECT_NEAR(one.best_evaluation().x[0], 2.0, 0.2) << "one local search from k1 = 1 stays in the near well";
  EXPECT_TRUE(one.optima.empty());

  o.starts = 8;
  const DriverPlan plan = PlanStages(o, false);
  EXPECT_TRUE(plan.polish);
  const OptimizationOutcome many = RunOptimization(problem, spec, plan, 1, {}, TwoWells());
  ASSERT_EQ(many.start_points.size(), 8u);
  EXPECT_EQ(many.start_points[0], problem.start);
  ASSERT_EQ(many.optima.size(), 2u) << "both wells";
  EXPECT_NEAR(many.optima[0].x[0], 8.0, 0.2) << "the deeper first";
  EXPECT_NEAR(many.optima[1].x[0], 2.0, 0.2);
  EXPECT_EQ(many.optima[0].starts.size() + many.optima[1].starts.size(), 8u);
  EXPECT_EQ(many.optima[1].starts.front(), 0) << "the study's gains end in the near well";
  EXPECT_NEAR(many.best_evaluation().x[0], 8.0, 0.2);
  EXPECT_LT(many.best_evaluation().J, one.best_evaluation().J);
  EXPECT_EQ(many.stages.back().phase, "polish");
}

TEST(MultiStart, StartPointsAreTheStudysGainsThenSobolPointsInTheBoxLogSpacedOverDecades) {
  Problem problem = testing::TwoGainProblem(1);
  problem.lower = {0.001, 0.5};
  problem.upper = {10.0, 20.0};
  problem.start = {0.5, 5.0};
  const auto a = StartPoints(problem, 64, 3), b = StartPoints(problem, 64, 3), c = StartPoints(problem, 64, 4);
  EXPECT_EQ(a, b) << "deterministic in the seed";
  EXPECT_NE(a[1], c[1]);
  long below_one_percent = 0;
  for (const auto& x : a) {
    EXPECT_GE(x[0], 0.001);
    EXPECT_LE(x[0], 10.0);
    EXPECT_GE(x[1], 0.5);
    EXPECT_LE(x[1], 20.0);
    below_one_percent += x[0] < 0.1;
  }
  // Log-spaced over [0.001, 10]: half the decades lie below 0.1 (linear: 1 %).
  EXPECT_GE(below_one_percent, 24);
  EXPECT_NEAR(ScaledGain(0.1, 0.001, 10.0), 0.5, 1e-12);
  EXPECT_NEAR(ScaledGain(5.0, 0.5, 20.0), 4.5 / 19.5, 1e-12);
}

}  // namespace
}  // namespace tra::optimize
