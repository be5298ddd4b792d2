// The held-out check: its seeds never recur from the training set, the
// paired interval's arithmetic, and the verdict on a known improvement and
// on none.
#include "optimize/validation.hpp"

#include <gtest/gtest.h>

#include <set>
#include <utility>

#include "synthetic.hpp"

namespace tra::optimize {
namespace {

using testing::Bowl;
using testing::TwoGainProblem;

std::set<std::pair<long, std::uint64_t>> ScenarioSeeds(const Problem& p) {
  std::set<std::pair<long, std::uint64_t>> out;
  for (long i = 0; i < p.samples(); ++i) out.insert({p.ScenarioOf(i), p.SeedOf(i)});
  return out;
}

TEST(HeldOut, ItsSeedsNeverOverlapTheTrainingOnes) {
  for (long seeds : {1L, 4L}) {
    Problem training = TwoGainProblem(seeds);
    training.scenarios[1].params.sensor.seed = 3;  // scenarios with different first seeds
    const Problem held = HeldOutProblem(training, 4 * training.samples());
    EXPECT_EQ(held.samples(), 4 * training.samples());
    EXPECT_EQ(held.seeds, 4 * seeds);
    const auto a = ScenarioSeeds(training), b = ScenarioSeeds(held);
    EXPECT_EQ(b.size(), static_cast<size_t>(held.samples())) << "every held-out (scenario, seed) is new";
    for (const auto& k : b) EXPECT_EQ(a.count(k), 0u) << "scenario " << k.first << " seed " << k.second;
    // A second held-out set of the held-out one moves on again.
    for (const auto& k : ScenarioSeeds(HeldOutProblem(held, 3))) EXPECT_EQ(b.count(k), 0u);
  }
}

TEST(HeldOut, SamplesAreSpreadOverTheScenariosRoundingUp) {
  EXPECT_EQ(HeldOutProblem(TwoGainProblem(2), 5).seeds, 3);
  EXPECT_THROW(HeldOutProblem(TwoGainProblem(2), 0), std::invalid_argument);
}

// b - a = 1, 2, 3: mean 2, standard deviation 1, standard error 1/sqrt(3);
// Student's t with 2 degrees of freedom at 0.975 is 4.302653 (tables).
TEST(PairedInterval, MeanAndStudentTIntervalOfTheDifferences) {
  const auto ci = PairedInterval({0, 0, 0}, {1, 2, 3});
  EXPECT_DOUBLE_EQ(ci[0], 2.0);
  EXPECT_NEAR(ci[1], 2.0 - 4.302653 / std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(ci[2], 2.0 + 4.302653 / std::sqrt(3.0), 1e-6);
}

Evaluation Train(const Problem& p, Objective& o, const std::vector<double>& x) {
  return x == p.start ? o.EvaluateStart() : o.Evaluate(x);
}

TEST(Validate, AKnownImprovementIsValidatedAndNoChangeIsNot) {
  const Problem problem = TwoGainProblem(2);
  Objective objective(problem, MakeObjectiveSpec(OptimizeOptions{}, problem), Bowl(problem), 1);
  const Evaluation start = Train(problem, objective, problem.start);
  const Evaluation best = objective.Evaluate({3.0, 7.0});
  long calls = 0;
  const SampleFactory factory = [&calls](const Problem& held) {
    return SampleFunction(testing::Counting{Bowl(held), &calls});
  };
  const ValidationResult v =
      ValidateOnHeldOut(problem, objective.spec(), objective.normalizers(), start, best, 16, 1, factory);
  EXPECT_EQ(v.samples, 16);
  EXPECT_EQ(calls, 32) << "start and best, 16 held-out simulations each";
  EXPECT_EQ(v.start.samples.size(), 16u);
  EXPECT_TRUE(v.validated);
  EXPECT_LT(v.ci_high, 0);
  EXPECT_LT(v.J_best, v.J_start);
  EXPECT_EQ(v.train_J_start, start.J);

  const ValidationResult same =
      ValidateOnHeldOut(problem, objective.spec(), objective.normalizers(), start, start, 16, 1, factory);
  EXPECT_EQ(same.mean_difference, 0.0);
  EXPECT_FALSE(same.validated) << "no improvement: the interval [0, 0] does not lie below 0";
}

}  // namespace
}  // namespace tra::optimize
