// The optimiser plumbing on synthetic objectives whose minimiser is known by
// construction (tests/optimize/synthetic.hpp), through the same Problem ->
// Objective -> Driver -> NLopt path as the simulations: every listed
// algorithm finds it, constraints hold at the solution, algorithms that cannot
// take constraints are refused, failures are penalised and recorded.
#include "optimize/driver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "optimize/run.hpp"
#include "synthetic.hpp"

namespace tra::optimize {
namespace {

using testing::Bowl;
using testing::TwoGainProblem;

// J of these tests weighs RMSE alone (w_tv = 0, not the default), as their expected values.
OptimizationOutcome Optimise(const Problem& problem, OptimizeOptions o, SampleFunction fn) {
  o.w_tv = 0;
  const ObjectiveSpec spec = MakeObjectiveSpec(o, problem);
  const DriverPlan plan = PlanStages(o, !spec.constraints.empty());
  return RunOptimization(problem, spec, plan, 1, {}, std::move(fn));
}

// J at the minimiser (3, 7) of the bowl with w_rmse = 1, statistic = mean:
// the start (5, 5) has rmse = scale (1 + (5-3)^2 + (5-7)^2/4) = 6 scale, so a
// sample at (3, 7) costs scale / (6 mean_seeds(scale)) and the mean over a
// scenario's seeds of scale / mean(scale) is 1: J* = 1/6, J(start) = 1.
constexpr double kJStar = 1.0 / 6.0;

class KnownOptimum : public ::testing::TestWithParam<std::string> {};

TEST_P(KnownOptimum, EveryListedAlgorithmFindsTheMinimiser) {
  const Problem problem = TwoGainProblem();
  OptimizeOptions o;
  o.algorithm = GetParam();
  o.xtol_rel = 1e-8;
  o.max_evals = IsGlobal(GetParam()) ? 400 : 2000;
  o.polish_max_evals = 2000;
  o.population = 0;
  const OptimizationOutcome out = Optimise(problem, o, Bowl(problem));
  const Evaluation& best = out.best_evaluation();
  EXPECT_NEAR(best.x[0], 3.0, 2e-3) << GetParam();
  EXPECT_NEAR(best.x[1], 7.0, 4e-3) << GetParam();
  EXPECT_NEAR(best.J, kJStar, 1e-5) << GetParam();
  EXPECT_DOUBLE_EQ(out.start().J, 1.0);
  EXPECT_TRUE(best.feasible);
  EXPECT_EQ(out.stages.size(), IsGlobal(GetParam()) ? 2u : 1u) << "a global algorithm is polished";
  for (const auto& s : out.stages) EXPECT_GT(s.code, 0) << s.phase << " " << s.code_name << " " << s.message;
}

INSTANTIATE_TEST_SUITE_P(Algorithms, KnownOptimum,
                         ::testing::Values("LN_BOBYQA", "LN_COBYLA", "LN_SBPLX", "LN_NELDERMEAD", "GN_DIRECT_L",
                                           "GN_CRS2_LM", "GN_ISRES", "GN_MLSL_LDS"),
                         [](const auto& info) { return info.param; });

// A gradient-based algorithm on samples that are not the problem's simulations (the bowl): no exact
// gradient, so central differences of J, counted and explained; it still finds the minimiser.
TEST(KnownOptimum, AGradientAlgorithmWithoutExactGradientsUsesDifferencesAndSaysWhy) {
  const Problem problem = TwoGainProblem();
  OptimizeOptions o;
  o.algorithm = "LD_SLSQP";
  o.xtol_rel = 1e-8;
  o.max_evals = 200;
  const OptimizationOutcome out = Optimise(problem, o, Bowl(problem));
  EXPECT_NEAR(out.best_evaluation().x[0], 3.0, 1e-4);
  EXPECT_NEAR(out.best_evaluation().x[1], 7.0, 1e-4);
  EXPECT_EQ(out.exact_gradients, 0);
  EXPECT_GT(out.difference_gradients, 0);
  EXPECT_EQ(out.why_differences, "the samples are not the problem's simulations");
  EXPECT_EQ(out.differentiated_simulations, 0) << "no exact gradient can exist: no runs with derivatives";
  // Every evaluation simulated, start and central differences included, is one plain run per sample.
  EXPECT_EQ(out.simulations, out.computed * problem.samples());
}

TEST(KnownOptimum, WeightedEffortMovesTheMinimiserWhereTheAlgebraSays) {
  // Per scenario, mean over seeds of the cost: (1 + (k1-3)^2 + (k2-7)^2/4)/6
  // + w k1/5 (effort0 = 100 scale * 5); d/dk1 = 0 at k1 = 3 - 6 w / 10.
  const Problem problem = TwoGainProblem();
  OptimizeOptions o;
  o.w_effort = 0.5;
  o.xtol_rel = 1e-9;
  const OptimizationOutcome out = Optimise(problem, o, Bowl(problem));
  EXPECT_NEAR(out.best_evaluation().x[0], 3.0 - 0.6 * 0.5, 1e-4);
  EXPECT_NEAR(out.best_evaluation().x[1], 7.0, 1e-4);
}

TEST(KnownOptimum, WorstAndMeanPlusStdShareTheMinimiser) {
  for (Statistic s : {Statistic::kWorst, Statistic::kMeanStd}) {
    const Problem problem = TwoGainProblem(3);
    OptimizeOptions o;
    o.statistic = s;
    o.std_k = 2;
    o.xtol_rel = 1e-9;
    const OptimizationOutcome out = Optimise(problem, o, Bowl(problem));
    EXPECT_NEAR(out.best_evaluation().x[0], 3.0, 1e-4) << StatisticName(s);
    EXPECT_NEAR(out.best_evaluation().x[1], 7.0, 1e-4) << StatisticName(s);
    EXPECT_GT(out.start().J, 1.0) << "worst and mean+k std exceed the mean at the start";
  }
}

TEST(KnownOptimum, TheFirstCallAtTheStartIsCachedNotSimulated) {
  const Problem problem = TwoGainProblem();
  long calls = 0;
  OptimizeOptions o;
  o.max_evals = 30;
  const OptimizationOutcome out = Optimise(problem, o, testing::Counting{Bowl(problem), &calls});
  ASSERT_GE(out.history.size(), 2u);
  EXPECT_TRUE(out.history[1].cached) << "BOBYQA evaluates x0 first";
  EXPECT_EQ(out.history[1].J, out.history[0].J);
  EXPECT_EQ(calls, out.computed * problem.samples());
  EXPECT_EQ(out.stages[0].evaluations + 1, static_cast<long>(out.history.size()));
}

class Constrained : public ::testing::TestWithParam<std::pair<std::string, std::string>> {};

TEST_P(Constrained, TheConstraintHoldsAtTheSolution) {
  // saturated_fraction = k1 / 10 <= 0.2 cuts the bowl at k1 = 2: the
  // constrained minimiser is (2, 7).
  const Problem problem = TwoGainProblem();
  OptimizeOptions o;
  o.algorithm = GetParam().first;
  o.local_algorithm = GetParam().second;
  o.max_saturated_fraction = 0.2;
  o.constraint_tol = 1e-8;
  o.xtol_rel = 1e-8;
  o.max_evals = IsGlobal(o.algorithm) ? 600 : 3000;
  o.polish_max_evals = 3000;
  const OptimizationOutcome out = Optimise(problem, o, Bowl(problem));
  const Evaluation& best = out.best_evaluation();
  ASSERT_TRUE(best.feasible) << o.algorithm;
  for (const auto& s : best.samples) EXPECT_LE(s.metrics.saturated_fraction, 0.2 + 1e-8 * 0.2) << o.algorithm;
  EXPECT_NEAR(best.x[0], 2.0, 1e-3) << o.algorithm;
  EXPECT_NEAR(best.x[1], 7.0, 5e-3) << o.algorithm;
  // Two constraints: one per scenario.
  ASSERT_EQ(best.constraints.size(), 2u);
  EXPECT_LE(best.MaxViolation(), 1e-8);
}

INSTANTIATE_TEST_SUITE_P(Algorithms, Constrained,
                         ::testing::Values(std::make_pair("LN_COBYLA", "auto"), std::make_pair("GN_ISRES", "auto"),
                                           std::make_pair("AUGLAG", "LN_BOBYQA")),
                         [](const auto& info) { return info.param.first; });

TEST(Constrained, OvershootConstraintOnlyInConstantReferenceScenarios) {
  const Problem problem = TwoGainProblem();
  OptimizeOptions o;
  o.max_overshoot_pct = 6.0;  // overshoot = k2: the minimiser moves to (3, 6)
  o.algorithm = "LN_COBYLA";
  o.xtol_rel = 1e-9;
  const ObjectiveSpec spec = MakeObjectiveSpec(o, problem);
  ASSERT_EQ(spec.constraints.size(), 1u) << "scenario b has a cosine reference";
  EXPECT_EQ(spec.constraints[0].name, "max_overshoot_pct[a]");
  const OptimizationOutcome out = Optimise(problem, o, Bowl(problem));
  EXPECT_NEAR(out.best_evaluation().x[1], 6.0, 1e-3);
  EXPECT_TRUE(out.best_evaluation().feasible);
}

TEST(Refusal, AlgorithmsThatCannotTakeConstraintsAreRefusedNamingOnesThatCan) {
  OptimizeOptions o;
  o.max_abs_u = 20;
  for (const char* name : {"LN_BOBYQA", "LN_SBPLX", "LN_NELDERMEAD", "GN_DIRECT_L", "GN_CRS2_LM", "GN_MLSL_LDS"}) {
    o.algorithm = name;
    try {
      PlanStages(o, true);
      ADD_FAILURE() << name << " was accepted with constraints";
    } catch (const std::invalid_argument& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("optimize.algorithm"), std::string::npos) << m;
      EXPECT_NE(m.find(name), std::string::npos) << m;
      for (const char* can : {"LN_COBYLA", "GN_ISRES", "AUGLAG"}) EXPECT_NE(m.find(can), std::string::npos) << m;
    }
  }
  for (const char* name : {"LN_COBYLA", "GN_ISRES", "AUGLAG", "GN_AGS", "GN_ORIG_DIRECT"}) {
    o.algorithm = name;
    EXPECT_NO_THROW(PlanStages(o, true)) << name;
  }
}

TEST(Refusal, UnknownGradientAndBudgetlessAlgorithms) {
  OptimizeOptions o;
  o.algorithm = "LN_BOBYQAA";
  try {
    PlanStages(o, false);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("optimize.algorithm: unknown NLopt algorithm 'LN_BOBYQAA'"), std::string::npos) << m;
    for (const char* valid : {"LN_BOBYQA", "GN_DIRECT_L", "GN_CRS2_LM", "GN_ISRES", "GN_MLSL_LDS", "LN_SBPLX",
                              "LN_NELDERMEAD", "LN_COBYLA"})
      EXPECT_NE(m.find(valid), std::string::npos) << valid;
  }
  o.algorithm = "LD_MMA";
  EXPECT_EQ(PlanStages(o, false).main.algorithm, "LD_MMA") << "on the exact gradient of J";
  EXPECT_EQ(PlanStages(o, true).main.algorithm, "LD_MMA") << "with the constraints' gradients";
  o.algorithm = "LD_LBFGS";
  try {
    PlanStages(o, true);
    ADD_FAILURE() << "LD_LBFGS takes no constraints";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("optimize.algorithm: LD_LBFGS takes no inequality constraints"), std::string::npos) << m;
    for (const char* can : {"LD_MMA", "LD_SLSQP", "LD_CCSAQ", "LN_COBYLA"}) EXPECT_NE(m.find(can), std::string::npos) << m;
  }
  o.algorithm = "nlopt_ln_bobyqa";
  EXPECT_EQ(PlanStages(o, false).main.algorithm, "LN_BOBYQA") << "case and the NLOPT_ prefix do not matter";
  o.algorithm = "GN_DIRECT_L";
  o.max_evals = 0;
  EXPECT_THROW(PlanStages(o, false), std::invalid_argument);
  o.max_evals = 100;
  o.polish = false;
  EXPECT_FALSE(PlanStages(o, false).polish);
  o.polish = true;
  o.local_algorithm = "GN_CRS2_LM";
  EXPECT_THROW(PlanStages(o, false), std::invalid_argument) << "the polish must be local";
}

TEST(Failures, AFailingRegionIsPenalisedRecordedAndAvoided) {
  // Samples with k1 > 6 "diverge"; the minimiser (3, 7) lies outside that region.
  const Problem problem = TwoGainProblem();
  const SampleFunction bowl = Bowl(problem);
  SampleFunction fn = [bowl](const std::vector<double>& x, long sample, int worker) {
    if (x[0] > 6.0) {
      SampleOutcome o;
      o.status = Status::kNonFinite;
      o.message = "the state became non-finite at t = 0.5";
      return o;
    }
    return bowl(x, sample, worker);
  };
  OptimizeOptions o;
  o.algorithm = "GN_DIRECT_L";
  o.max_evals = 200;
  o.xtol_rel = 1e-8;
  const OptimizationOutcome out = Optimise(problem, o, fn);
  long failed = 0;
  for (const auto& e : out.history) {
    ASSERT_TRUE(std::isfinite(e.J));
    if (e.failed == 0) continue;
    ++failed;
    EXPECT_EQ(e.failed, problem.samples());
    EXPECT_EQ(e.J, o.penalty);
    EXPECT_FALSE(e.feasible);
    EXPECT_NE(e.failure.find("non_finite: the state became non-finite"), std::string::npos) << e.failure;
    EXPECT_EQ(e.samples[0].status, Status::kNonFinite);
  }
  EXPECT_GT(failed, 0) << "DIRECT samples the whole box, so it visits k1 > 6";
  EXPECT_NEAR(out.best_evaluation().x[0], 3.0, 1e-3);
  EXPECT_TRUE(out.best_evaluation().feasible);
}

TEST(Failures, APartlyFailingCandidateCostsThePenaltyOnItsFailedSamplesOnly) {
  const Problem problem = TwoGainProblem(2);
  const SampleFunction bowl = Bowl(problem);
  SampleFunction fn = [bowl](const std::vector<double>& x, long sample, int worker) {
    SampleOutcome o = bowl(x, sample, worker);
    if (sample == 3 && x[0] != 5.0) {
      o.status = Status::kSolverFailure;
      o.message = "CVode failed";
    }
    return o;
  };
  OptimizeOptions o;
  o.penalty = 100;
  const ObjectiveSpec spec = MakeObjectiveSpec(o, problem);
  Objective objective(problem, spec, fn, 1);
  objective.EvaluateStart();
  const Evaluation e = objective.Evaluate({3.0, 7.0});
  EXPECT_EQ(e.failed, 1);
  EXPECT_EQ(e.costs[3], 100.0);
  EXPECT_EQ(e.failure, "b seed 2: solver_failure: CVode failed");
  EXPECT_GT(e.J, 25.0);  // (3 * ~1/6 + 100) / 4
  EXPECT_TRUE(std::isfinite(e.J));
}

TEST(Best, FeasibleBeatsInfeasibleThenLowerJThenEarlier) {
  Evaluation a, b;
  a.index = 1;
  b.index = 2;
  a.feasible = false;
  a.J = 0.1;
  a.constraints = {0.5};
  b.feasible = true;
  b.J = 0.9;
  EXPECT_TRUE(Better(b, a));
  a.feasible = true;
  EXPECT_TRUE(Better(a, b));
  b.J = 0.1;
  EXPECT_TRUE(Better(a, b)) << "ties go to the earlier evaluation";
}

}  // namespace
}  // namespace tra::optimize
