// Thread-count invariance of whole optimisations on real (shortened)
// simulations: 1 and 2 threads give bit-identical histories, J and gains,
// for a deterministic and a stochastic (seeded) algorithm.
#include "optimize/run.hpp"

#include <gtest/gtest.h>

#include "model/options.hpp"
#include "optimize/setup.hpp"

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

}  // namespace
}  // namespace tra::optimize
