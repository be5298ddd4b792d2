// Whether an optimisation converged, on constructed histories whose best J
// and its fall over the last evaluations are known by hand.
#include "optimize/convergence.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tra::optimize {
namespace {

// Evaluations of J = j(i), feasible, indices from 0.
template <class F>
std::vector<Evaluation> History(long n, F j) {
  std::vector<Evaluation> h;
  for (long i = 0; i < n; ++i) {
    Evaluation e;
    e.index = i;
    e.J = j(i);
    e.feasible = true;
    h.push_back(e);
  }
  return h;
}

StageResult Stage(const std::string& phase, const std::string& stop, long first, long end) {
  StageResult s;
  s.phase = phase;
  s.algorithm = "LN_BOBYQA";
  s.code_name = stop;
  s.first = first;
  s.end = end;
  return s;
}

TEST(Convergence, TheWindowIsFiftyOrATenthOfTheStage) {
  EXPECT_EQ(ConvergenceWindow(1000), 100);
  EXPECT_EQ(ConvergenceWindow(501), 51);
  EXPECT_EQ(ConvergenceWindow(200), 50);
  EXPECT_EQ(ConvergenceWindow(30), 29) << "a stage shorter than the window: all but its first evaluation";
  EXPECT_EQ(ConvergenceWindow(1), 0);
}

// J = 1 - 0.001 i over 200 evaluations: over the last 50 the best falls from
// J(149) = 0.851 to J(199) = 0.801, by 0.05 / 0.801 = 6.24 %.
TEST(Convergence, ABudgetExhaustedWhileJFallsIsNotConverged) {
  const auto h = History(200, [](long i) { return 1 - 0.001 * static_cast<double>(i); });
  const StageConvergence s = AssessStage(h, Stage("main", "MAXEVAL_REACHED", 0, 200), 0);
  EXPECT_EQ(s.window, 50);
  EXPECT_NEAR(s.relative_change, 0.05 / 0.801, 1e-12);
  EXPECT_TRUE(s.budget_exhausted);
  EXPECT_TRUE(s.still_falling);
  const Convergence c = AssessRun(h, {Stage("main", "MAXEVAL_REACHED", 0, 200)});
  EXPECT_FALSE(c.converged);
  EXPECT_NE(c.Text().find("main LN_BOBYQA stopped at MAXEVAL_REACHED with the best J still falling (6.24 % over its "
                          "last 50 evaluations, above 0.1 %)"),
            std::string::npos)
      << c.Text();
  // The same fall, stopped by its tolerance: NLopt judged it converged.
  EXPECT_TRUE(AssessRun(h, {Stage("main", "XTOL_REACHED", 0, 200)}).converged);
  EXPECT_TRUE(AssessRun(h, {Stage("main", "MAXTIME_REACHED", 0, 200)}).converged == false);
}

// The best found 60 evaluations before the end and never bettered: the
// budget ran out, but J no longer falls. A fall of 0.05 % stays below 0.1 %.
TEST(Convergence, ABudgetExhaustedOnAFlatTailIsConverged) {
  const auto flat = History(200, [](long i) { return i < 140 ? 2.0 - 0.01 * static_cast<double>(i) : 0.6 + 1e-3 * (i % 3); });
  const StageConvergence s = AssessStage(flat, Stage("main", "MAXEVAL_REACHED", 0, 200), 0);
  EXPECT_EQ(s.relative_change, 0.0);
  EXPECT_FALSE(s.still_falling);
  const auto slow = History(200, [](long i) { return 1 - 1e-5 * static_cast<double>(i); });  // 0.05 % over 50
  EXPECT_FALSE(AssessStage(slow, Stage("main", "MAXEVAL_REACHED", 0, 200), 0).still_falling);
}

// The best so far of the whole run: a later stage that only finds worse
// points than an earlier one has nothing still falling; from its own first
// evaluation on (a Pareto point's own objective) it has.
TEST(Convergence, TheBestSoFarOfTheRunOrOfTheStageAlone) {
  auto h = History(100, [](long i) { return 0.5 - 0.001 * static_cast<double>(i); });  // stage 1 ends at 0.401
  const auto more = History(100, [](long i) { return 2.0 - 0.01 * static_cast<double>(i); });
  for (auto e : more) {
    e.index += 100;
    h.push_back(e);
  }
  const StageResult second = Stage("multistart 1", "MAXEVAL_REACHED", 100, 200);
  EXPECT_FALSE(AssessStage(h, second, 0).still_falling);
  const StageConvergence own = AssessStage(h, second, 100);
  EXPECT_TRUE(own.still_falling);
  EXPECT_NEAR(own.relative_change, (2.0 - 0.01 * 49 - (2.0 - 0.01 * 99)) / (2.0 - 0.01 * 99), 1e-12);
}

// A final polish starts from the best of the stages before it and alone decides.
TEST(Convergence, AFinalPolishAloneDecides) {
  const auto h = History(300, [](long i) { return i < 200 ? 1 - 0.001 * static_cast<double>(i) : 0.801; });
  const StageResult main = Stage("main", "MAXEVAL_REACHED", 0, 200), polish = Stage("polish", "XTOL_REACHED", 200, 300);
  const Convergence c = AssessRun(h, {main, polish});
  ASSERT_EQ(c.stages.size(), 2u);
  EXPECT_TRUE(c.stages[0].still_falling);
  EXPECT_FALSE(c.stages[0].decides);
  EXPECT_TRUE(c.converged);
  EXPECT_EQ(c.Text(), "converged");
  const auto falling = History(300, [](long i) { return 1 - 0.001 * static_cast<double>(i); });
  EXPECT_FALSE(AssessRun(falling, {main, Stage("polish", "MAXEVAL_REACHED", 200, 300)}).converged);
  // Without a polish every stage decides.
  EXPECT_FALSE(AssessRun(h, {main, Stage("widen1 main", "XTOL_REACHED", 200, 300)}).converged);
}

// An infeasible best at the start of the window and a feasible one at its end
// is the largest possible fall.
TEST(Convergence, BecomingFeasibleInTheWindowIsStillFalling) {
  auto h = History(100, [](long) { return 1.0; });
  for (auto& e : h) {
    e.feasible = e.index >= 90;
    e.constraints = {e.feasible ? 0.0 : 1.0};
  }
  const StageConvergence s = AssessStage(h, Stage("main", "MAXEVAL_REACHED", 0, 100), 0);
  EXPECT_TRUE(std::isinf(s.relative_change));
  EXPECT_TRUE(s.still_falling);
  EXPECT_EQ(StageConvergenceJson(s).at("relative_change"), "inf");
}

}  // namespace
}  // namespace tra::optimize
