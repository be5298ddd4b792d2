// The epsilon-constraint sweep on a synthetic trade-off whose front is known
// (effort grows with k1, RMSE is a bowl around k1 = 3): the front has the
// requested points, each meets its effort limit, they are non-dominated and
// ordered, and the comparison at equal effort interpolates along them.
#include "optimize/pareto.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "synthetic.hpp"

namespace tra::optimize {
namespace {

TEST(Pareto, FifteenWarmStartedPointsAlongAKnownFront) {
  const Problem problem = testing::TwoGainProblem(1);
  OptimizeOptions o;
  ParetoOptions p;
  p.points = 15;
  p.max_evals = 400;
  p.xtol_rel = 1e-8;
  const SampleFunction bowl = testing::Bowl(problem);
  const ParetoFront front = TraceFront(problem, o, p, 1, {}, bowl);
  ASSERT_EQ(front.points.size(), 16u) << "the raw least RMSE, then 15 points";
  EXPECT_EQ(front.points[0].kind, "min_rmse");
  EXPECT_EQ(front.points[1].kind, "knee");
  EXPECT_EQ(front.points.back().kind, "min_effort");
  // The ends: least RMSE at (3, 7); the knee a little below k1 = 3 (RMSE
  // within 0.2 % of the least); least effort at the lower bound k1 = 0.5.
  EXPECT_NEAR(front.points[0].x[0], 3.0, 1e-3);
  EXPECT_LT(front.points[1].x[0], 3.0);
  EXPECT_LE(front.points[1].set.rmse_rad, front.points[0].set.rmse_rad * (1 + p.rmse_slack) * (1 + 1e-6));
  EXPECT_NEAR(front.points.back().x[0], 0.5, 1e-6);
  // Mean effort over the two scenarios: 100 k1 (1 + 1.5) / 2 = 125 k1.
  for (size_t i = 2; i + 1 < front.points.size(); ++i) {
    const ParetoPoint& q = front.points[i];
    EXPECT_TRUE(q.feasible) << i;
    EXPECT_LE(q.set.effort, q.epsilon * (1 + 1e-5)) << i;
    EXPECT_NEAR(q.x[0], q.epsilon / 125.0, 2e-3) << "the limit is active: k1 = eps / 125";
    EXPECT_NEAR(q.x[1], 7.0, 2e-2);
    EXPECT_LT(q.set.effort, front.points[i - 1].set.effort);
    EXPECT_GT(q.set.rmse_rad, front.points[i - 1].set.rmse_rad);
  }
  EXPECT_EQ(front.Front().size(), 16u) << "no point dominates another";
  // The neighbour's warm start makes later points cheap.
  EXPECT_LT(front.points[7].evaluations, p.max_evals);
  // RmseAt interpolates between points and is NaN outside the front.
  const double e = 0.5 * (front.points[3].set.effort + front.points[4].set.effort);
  EXPECT_NEAR(front.RmseAt(e), 0.5 * (front.points[3].set.rmse_rad + front.points[4].set.rmse_rad), 1e-12);
  EXPECT_TRUE(std::isnan(front.RmseAt(1e9)));
  const auto cmp = CompareAtEqualEffort({front, front}, 5);
  ASSERT_EQ(cmp.size(), 5u);
  EXPECT_EQ(cmp[2].rmse_rad[0], cmp[2].rmse_rad[1]);
}

}  // namespace
}  // namespace tra::optimize
