// The robust objective: every candidate simulated on the same uncertain
// samples and noise (common random numbers: J is a function of the gains),
// the quantile statistic, the chance constraint's count, the held-out
// samples of a robust problem. Mirrors the robust parts of objective.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "optimize/objective.hpp"
#include "optimize/setup.hpp"
#include "optimize/validation.hpp"
#include "synthetic.hpp"

#ifndef TRA_SOURCE_DIR
#define TRA_SOURCE_DIR "."
#endif

namespace tra::optimize {
namespace {

// Case 1 and 2 at 0.3 s, k1 varied, mass.m and plant.l uncertain, `draws` Sobol samples x 1 seed.
Problem RobustCases(long draws) {
  Setup s;
  s.options.seeds = 1;
  s.options.params = {"k1"};
  s.scenario_files = {TRA_SOURCE_DIR "/studies/case1.ini", TRA_SOURCE_DIR "/studies/case2.ini"};
  s.model_overrides = {{"sim.t_end", "0.3"}};
  Problem p = LoadProblem(s);
  auto set = std::make_shared<RobustSet>();
  montecarlo::UncertainInput m, l;
  m.option = "mass.m";
  m.distribution = montecarlo::Distribution::Parse("uniform(1, 5)");
  l.option = "plant.l";
  l.distribution = montecarlo::Distribution::Parse("uniform(0.4, 0.6)");
  set->inputs = {m, l};
  set->fail_if = montecarlo::ParseRequirements("rmse_deg > 4.9");
  p.robust = set;
  p.draws = draws;
  return p;
}

TEST(Robust, CommonRandomNumbersMakeJADeterministicFunctionOfTheGains) {
  const Problem problem = RobustCases(4);
  ASSERT_EQ(problem.samples(), 8);
  OptimizeOptions o;
  auto evaluate = [&](int threads, const std::vector<double>& x) {
    Objective objective(problem, MakeObjectiveSpec(o, problem), SimulationSamples(problem, threads), threads);
    objective.EvaluateStart();
    return objective.Evaluate(x);
  };
  const Evaluation a = evaluate(1, {20.0}), b = evaluate(2, {20.0}), c = evaluate(1, {25.0});
  ASSERT_EQ(a.failed, 0) << a.failure;
  EXPECT_EQ(a.J, b.J) << "same samples and noise, whatever the threads";
  for (size_t i = 0; i < a.samples.size(); ++i) EXPECT_EQ(a.samples[i].metrics.rmse_rad, b.samples[i].metrics.rmse_rad);
  EXPECT_NE(a.J, c.J) << "other gains, other J";
  // The uncertain samples differ from each other: the four draws of a scenario do not give one RMSE.
  std::set<double> rmse;
  for (long i = 0; i < 4; ++i) rmse.insert(a.samples[static_cast<size_t>(i)].metrics.rmse_rad);
  EXPECT_EQ(rmse.size(), 4u);
}

// Samples 0 and 4 of 8 fail fail_if (2 / 8 = 0.25), sample 5 fails its
// simulation (a failure too): 3 / 8 = 0.375 of the set fails.
TEST(Robust, TheChanceConstraintCountsFailedRequirementsAndFailedRuns) {
  const Problem problem = testing::TwoGainProblem(4);
  const SampleFunction bowl = testing::Bowl(problem);
  const SampleFunction marked = [bowl](const std::vector<double>& x, long i, int w) {
    SampleOutcome o = bowl(x, i, w);
    o.requirement_failed = i % 4 == 0;
    if (i == 5 && x[0] != 5.0) o.status = Status::kSolverFailure;  // the start must run
    return o;
  };
  OptimizeOptions opt;
  opt.max_fail_probability = 0.25;
  Objective objective(problem, MakeObjectiveSpec(opt, problem), marked, 1);
  ASSERT_EQ(objective.spec().constraints.size(), 1u);
  EXPECT_EQ(objective.spec().constraints[0].name, "max_fail_probability");
  const Evaluation start = objective.EvaluateStart();
  EXPECT_DOUBLE_EQ(start.constraints[0], 0.0) << "2 / 8 = 0.25: on the limit";
  EXPECT_TRUE(start.feasible);
  const Evaluation other = objective.Evaluate({4.0, 5.0});
  EXPECT_DOUBLE_EQ(other.constraints[0], (0.375 - 0.25) / 0.25);
  EXPECT_FALSE(other.feasible);
  opt.max_fail_probability = 0.5;
  objective.set_spec(MakeObjectiveSpec(opt, problem));
  EXPECT_DOUBLE_EQ(objective.Evaluate({4.0, 5.0}).constraints[0], (0.375 - 0.5) / 0.5);
}

TEST(Robust, QuantileInterpolatesBetweenOrderStatistics) {
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.9), 3.7);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.0), 1.0);
}

TEST(Robust, HeldOutUncertainSamplesAndSeedsAreNew) {
  Problem training = testing::TwoGainProblem(2);
  training.robust = std::make_shared<RobustSet>();
  training.draws = 8;
  const Problem held = HeldOutProblem(training, 4 * training.samples());
  EXPECT_EQ(held.samples(), 4 * training.samples());
  std::set<long> train_draws, held_draws;
  for (long i = 0; i < training.samples(); ++i) train_draws.insert(training.DrawOf(i));
  for (long i = 0; i < held.samples(); ++i) held_draws.insert(held.DrawOf(i));
  EXPECT_EQ(held_draws.size(), 32u);
  for (long d : held_draws) EXPECT_EQ(train_draws.count(d), 0u) << "uncertain sample " << d;
  EXPECT_GE(held.seed_offset, static_cast<std::uint64_t>(training.seeds)) << "and new noise seeds";
}


// The exact gradient of a robust J: the mean of the samples' cost gradients, a quantile's (and worst's)
// interpolated order statistics, mean + k std's; each agrees with central differences of J computed here,
// and J is Evaluate's bit for bit (the robust samples' runs with derivatives are the plain runs).
TEST(Robust, ExactGradientOfEachStatisticAgreesWithCentralDifferences) {
  Problem problem = RobustCases(4);
  for (const Statistic statistic : {Statistic::kMean, Statistic::kQuantile, Statistic::kWorst, Statistic::kMeanStd}) {
    OptimizeOptions o;
    o.statistic = statistic;
    o.quantile_q = 0.8;  // h = 5.6 of 8 costs: between the 6th and 7th
    o.w_effort = 0.3;
    Objective objective(problem, MakeObjectiveSpec(o, problem), SimulationSamples(problem, 2), 2);
    objective.AllowExactGradient(true);
    objective.EvaluateStart();
    const std::vector<double> x = {21.0};
    const GradientEvaluation g = objective.EvaluateWithGradient(x);
    ASSERT_TRUE(g.ok) << g.why;
    EXPECT_EQ(g.at.J, objective.Evaluate(x).J);
    const double h = 1e-6 * x[0];
    const double fd = (objective.Evaluate({x[0] + h}).J - objective.Evaluate({x[0] - h}).J) / (2 * h);
    EXPECT_NE(fd, 0);
    EXPECT_NEAR(g.gradient[0], fd, 1e-6 * std::fabs(fd)) << static_cast<int>(statistic);
  }
}

// The statistic's weights by hand: costs {4, 1, 3, 2} (order 1 2 3 4 at samples 1 3 2 0).
TEST(Robust, StatisticWeightsAreThoseOfTheInterpolatedOrderStatistics) {
  ObjectiveSpec spec;
  std::string why;
  const std::vector<double> costs = {4, 1, 3, 2};
  EXPECT_EQ(StatisticWeights(spec, costs, why), std::vector<double>(4, 0.25));
  spec.statistic = Statistic::kQuantile;
  spec.quantile_q = 0.9;  // h = 2.7: 0.3 of the 3rd (3, sample 2) + 0.7 of the 4th (4, sample 0)
  std::vector<double> w = StatisticWeights(spec, costs, why);
  ASSERT_EQ(w.size(), 4u) << why;
  EXPECT_NEAR(w[0], 0.7, 1e-15);
  EXPECT_NEAR(w[2], 0.3, 1e-15);
  EXPECT_EQ(w[1], 0);
  EXPECT_EQ(w[3], 0);
  spec.statistic = Statistic::kWorst;
  EXPECT_EQ(StatisticWeights(spec, costs, why), (std::vector<double>{1, 0, 0, 0}));
  // mean + k std against a central difference of the statistic itself.
  spec.statistic = Statistic::kMeanStd;
  spec.std_k = 1.5;
  w = StatisticWeights(spec, costs, why);
  ASSERT_EQ(w.size(), 4u) << why;
  auto mean_std = [&](std::vector<double> c) {
    double m = 0, ss = 0;
    for (double v : c) m += v / 4;
    for (double v : c) ss += (v - m) * (v - m);
    return m + 1.5 * std::sqrt(ss / 4);
  };
  for (size_t i = 0; i < 4; ++i) {
    std::vector<double> up = costs, down = costs;
    up[i] += 1e-6;
    down[i] -= 1e-6;
    EXPECT_NEAR(w[i], (mean_std(up) - mean_std(down)) / 2e-6, 1e-8) << i;
  }
  // A tie at a used order statistic: no derivative, and why.
  spec.statistic = Statistic::kQuantile;
  spec.quantile_q = 0.9;
  why.clear();
  EXPECT_TRUE(StatisticWeights(spec, {4, 1, 4, 2}, why).empty());
  EXPECT_NE(why.find("two samples tie at the order statistic"), std::string::npos) << why;
  why.clear();
  EXPECT_EQ(StatisticWeights(spec, {4, 1, 3, 3.5}, why).size(), 4u) << "no tie: " << why;
  spec.statistic = Statistic::kMeanStd;
  EXPECT_TRUE(StatisticWeights(spec, {2, 2, 2, 2}, why).empty());
}

}  // namespace
}  // namespace tra::optimize
