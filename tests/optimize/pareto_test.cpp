// The epsilon-constraint sweep on a synthetic trade-off whose front is known
// (effort grows with k1, RMSE is a bowl around k1 = 3): the front has the
// requested points, each meets its effort limit, they are non-dominated and
// ordered, and the comparison at equal effort interpolates along them. An RMSE
// plateau checks the dominance marks; fronts written by hand check the
// filtering, the order, RmseAt and the comparison against hand-computed values.
#include "optimize/pareto.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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
  // The dominance marks, against a brute-force pairwise comparison.
  for (const ParetoPoint& q : front.points) {
    bool dominated = false;
    for (const ParetoPoint& r : front.points)
      if (&r != &q && r.feasible && q.feasible && r.set.effort <= q.set.effort && r.set.rmse_rad <= q.set.rmse_rad &&
          (r.set.effort < q.set.effort || r.set.rmse_rad < q.set.rmse_rad))
        dominated = true;
    EXPECT_EQ(q.dominated, dominated) << q.index;
    EXPECT_EQ(q.dominated_by, -1) << q.index;
  }
  // The comparison of one front spans it from the least effort (the
  // min_effort point) to the largest (the raw least RMSE).
  const auto cmp = CompareAtEqualEffort({front}, 5);
  ASSERT_EQ(cmp.size(), 5u);
  EXPECT_EQ(cmp.front().effort, front.points.back().set.effort);
  EXPECT_EQ(cmp.front().rmse_rad[0], front.points.back().set.rmse_rad);
  EXPECT_EQ(cmp.back().effort, front.points[0].set.effort);
  EXPECT_EQ(cmp.back().rmse_rad[0], front.points[0].set.rmse_rad);
}

// pareto.trade = tv_u: the same bowl with TV(u) in the place of the effort
// (tv_u = 3 x the bowl's effort, the effort constant): the front is the same
// curve in k1, its limits on the mean TV(u), k1 = eps / 375, and its least-TV
// end at the lower bound.
TEST(Pareto, TradedAgainstTvTheSameBowlGivesTheSameFrontOnTheTvAxis) {
  const Problem problem = testing::TwoGainProblem(1);
  OptimizeOptions o;
  ParetoOptions p;
  p.points = 6;
  p.max_evals = 400;
  p.xtol_rel = 1e-8;
  p.trade = Trade::kTvU;
  const SampleFunction bowl = testing::Bowl(problem);
  const SampleFunction tv_bowl = [bowl](const std::vector<double>& x, long sample, int worker) {
    SampleOutcome out = bowl(x, sample, worker);
    out.metrics.tv_u = 3 * out.metrics.effort;
    out.metrics.effort = 1.0;
    return out;
  };
  const ParetoFront front = TraceFront(problem, o, p, 1, {}, tv_bowl);
  ASSERT_EQ(front.points.size(), 7u);
  EXPECT_TRUE(front.tv);
  EXPECT_EQ(front.points.back().kind, "min_tv_u");
  EXPECT_NEAR(front.points[0].x[0], 3.0, 1e-3);
  EXPECT_NEAR(front.points.back().x[0], 0.5, 1e-6);
  for (size_t i = 2; i + 1 < front.points.size(); ++i) {
    const ParetoPoint& q = front.points[i];
    EXPECT_TRUE(q.feasible) << i;
    EXPECT_LE(q.set.tv_u, q.epsilon * (1 + 1e-5)) << i;
    EXPECT_NEAR(q.x[0], q.epsilon / 375.0, 2e-3) << "the TV(u) limit is active";
    EXPECT_LT(q.set.tv_u, front.points[i - 1].set.tv_u);
  }
  EXPECT_EQ(front.Front().size(), 7u);
  const double t = 0.5 * (front.points[3].set.tv_u + front.points[4].set.tv_u);
  EXPECT_NEAR(front.RmseAt(t), 0.5 * (front.points[3].set.rmse_rad + front.points[4].set.rmse_rad), 1e-12);
  const auto cmp = CompareAtEqualEffort({front}, 3);
  ASSERT_EQ(cmp.size(), 3u);
  EXPECT_EQ(cmp.front().effort, front.points.back().set.tv_u) << "the comparison runs along TV(u)";
}

// The marks must also be set where a point is dominated: an RMSE plateau,
// rmse = scale (1 + (k1 - 3)^2 for k1 > 3, else 1), independent of k2, with
// effort = 100 scale k1. Every point with k1 <= 3 has the least RMSE, so the
// raw least-RMSE point (the optimiser stops somewhere on the plateau, or just
// above its edge) is dominated by the knee and the least-effort point, both at
// the lower bound k1 = 0.5, where nothing has less effort.
TEST(Pareto, OnAPlateauTheRawLeastRmseIsDominated) {
  const Problem problem = testing::TwoGainProblem(1);
  const Problem* pp = &problem;
  const SampleFunction plateau = [pp](const std::vector<double>& x, long sample, int) {
    SampleOutcome o;
    o.status = Status::kOk;
    const double scale = 1.0 + 0.5 * static_cast<double>(pp->ScenarioOf(sample));
    const double above = std::max(0.0, x[0] - 3.0);
    o.metrics.rmse_rad = scale * (1.0 + above * above);
    o.metrics.rmse_deg = o.metrics.rmse_rad * 180.0 / kPi;
    o.metrics.effort = 100.0 * scale * x[0];
    o.metrics.tv_u = 1.0;
    o.metrics.max_abs_u = 10.0 * x[0];
    o.metrics.saturated_fraction = x[0] / 10.0;
    o.metrics.overshoot_pct = x[1];
    return o;
  };
  ParetoOptions p;
  p.points = 4;
  const ParetoFront front = TraceFront(problem, OptimizeOptions{}, p, 1, {}, plateau);
  ASSERT_EQ(front.points.size(), 5u);
  ASSERT_TRUE(front.points[0].feasible);
  EXPECT_GT(front.points[0].x[0], 0.5 + 1e-3) << "the raw least RMSE stops on the plateau, not at its far end";
  EXPECT_TRUE(front.points[0].dominated);
  // The point named as dominating each dominated one does dominate it, and
  // has the least effort of those that do (a brute-force pass over the points).
  for (const ParetoPoint& q : front.points) {
    const ParetoPoint* least = nullptr;
    for (const ParetoPoint& r : front.points)
      if (&r != &q && r.feasible && q.feasible && r.set.effort <= q.set.effort && r.set.rmse_rad <= q.set.rmse_rad &&
          (r.set.effort < q.set.effort || r.set.rmse_rad < q.set.rmse_rad) && (!least || r.set.effort < least->set.effort))
        least = &r;
    EXPECT_EQ(q.dominated_by, least ? least->index : -1) << q.index;
  }
  EXPECT_EQ(front.points[0].dominated_by, 1)
      << "the knee and the least-effort point both sit at k1 = 0.5; of the two the first in sweep order";
  EXPECT_NEAR(front.points.back().x[0], 0.5, 1e-6);
  EXPECT_FALSE(front.points.back().dominated) << "nothing has less effort";
  for (const ParetoPoint* q : front.Front()) EXPECT_FALSE(q->dominated);
  EXPECT_LT(front.Front().size(), front.points.size());
}

ParetoPoint Point(double effort, double rmse_rad, bool feasible = true, bool dominated = false) {
  ParetoPoint p;
  p.set = ScenarioSummary{rmse_rad, effort, 0, 0, 0, 0};
  p.feasible = feasible;
  p.dominated = dominated;
  return p;
}

// Two fronts written by hand, in sweep order (not by effort):
// a: (40, 1) dominated by the knee (30, 1), (20, 2), (15, 1.5) infeasible, (10, 4);
// b: (36, 0.6), (24, 1.2), (12, 3).
ParetoFront FrontA() {
  ParetoFront f;
  f.points = {Point(40, 1, true, true), Point(30, 1), Point(20, 2), Point(15, 1.5, false), Point(10, 4)};
  return f;
}
ParetoFront FrontB() {
  ParetoFront f;
  f.points = {Point(36, 0.6), Point(24, 1.2), Point(12, 3)};
  return f;
}

TEST(Pareto, TheFrontKeepsFeasibleNonDominatedPointsByIncreasingEffort) {
  const ParetoFront a = FrontA();
  const auto f = a.Front();
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0], &a.points[4]);
  EXPECT_EQ(f[1], &a.points[2]);
  EXPECT_EQ(f[2], &a.points[1]);
}

TEST(Pareto, RmseAtInterpolatesLinearlyBetweenTheFrontsPoints) {
  const ParetoFront a = FrontA();
  EXPECT_EQ(a.RmseAt(10), 4.0);
  EXPECT_EQ(a.RmseAt(12.5), 3.5);  // 4 + 0.25 (2 - 4)
  EXPECT_EQ(a.RmseAt(15), 3.0);    // not the infeasible point's 1.5
  EXPECT_EQ(a.RmseAt(20), 2.0);
  EXPECT_EQ(a.RmseAt(25), 1.5);    // 2 + 0.5 (1 - 2)
  EXPECT_EQ(a.RmseAt(30), 1.0);
  // Outside [10, 30]: the dominated point at 40 does not extend the front.
  EXPECT_TRUE(std::isnan(a.RmseAt(9.5)));
  EXPECT_TRUE(std::isnan(a.RmseAt(35)));
  EXPECT_TRUE(std::isnan(ParetoFront{}.RmseAt(1)));
}

TEST(Pareto, EqualEffortComparisonSpansTheOverlapOfTheFronts) {
  // Overlap [max(10, 12), min(30, 36)] = [12, 30] in 4 steps: 12 18 24 30.
  const auto cmp = CompareAtEqualEffort({FrontA(), FrontB()}, 4);
  ASSERT_EQ(cmp.size(), 4u);
  const double effort[] = {12, 18, 24, 30};
  // a: 4 + 0.2 (2 - 4), 4 + 0.8 (2 - 4), 2 + 0.4 (1 - 2), 1;
  // b: 3, 3 + 0.5 (1.2 - 3), 1.2, 1.2 + 0.5 (0.6 - 1.2).
  const double a[] = {3.6, 2.4, 1.6, 1.0}, b[] = {3.0, 2.1, 1.2, 0.9};
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(cmp[i].effort, effort[i]) << i;
    ASSERT_EQ(cmp[i].rmse_rad.size(), 2u);
    EXPECT_NEAR(cmp[i].rmse_rad[0], a[i], 1e-14) << i;
    EXPECT_NEAR(cmp[i].rmse_rad[1], b[i], 1e-14) << i;
  }
  // Fronts that do not overlap, or one without a feasible point: no rows.
  ParetoFront far;
  far.points = {Point(50, 0.5), Point(60, 0.4)};
  EXPECT_TRUE(CompareAtEqualEffort({FrontA(), far}, 4).empty());
  ParetoFront none;
  none.points = {Point(20, 1, false)};
  EXPECT_TRUE(CompareAtEqualEffort({FrontA(), none}, 4).empty());
}

// The per-seed range of a point: 2 scenarios x 3 seeds, samples
// scenario-major then seed; seed k's mean over the scenarios, then the least
// and the largest of those; one failed sample makes it NaN.
TEST(Pareto, SeedRangeIsTheSpreadOfThePerSeedMeans) {
  Problem problem = testing::TwoGainProblem(3);
  problem.scenarios.resize(2);
  ASSERT_EQ(problem.samples(), 6);
  Evaluation e;
  const double rmse[6] = {1.0, 2.0, 3.0, 5.0, 2.0, 1.0};  // case a seeds 0..2, case b seeds 0..2
  for (double r : rmse) {
    SampleOutcome o;
    o.status = Status::kOk;
    o.metrics.rmse_rad = r;
    e.samples.push_back(o);
  }
  double lo = 0, hi = 0;
  SeedRange(problem, e, lo, hi);
  EXPECT_DOUBLE_EQ(lo, 2.0);  // seeds: (1 + 5) / 2 = 3, (2 + 2) / 2 = 2, (3 + 1) / 2 = 2
  EXPECT_DOUBLE_EQ(hi, 3.0);
  e.samples[4].status = Status::kSolverFailure;
  SeedRange(problem, e, lo, hi);
  EXPECT_TRUE(std::isnan(lo));
  EXPECT_TRUE(std::isnan(hi));
}

}  // namespace
}  // namespace tra::optimize
