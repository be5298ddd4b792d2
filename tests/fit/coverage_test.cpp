// The 95 % intervals checked on synthetic data (src/fit/coverage.hpp): 10
// repetitions here, 50 in the paper report.
//
// Pass threshold: every parameter's interval holds its true value in at least
// 8 of the 10 repetitions. If the intervals are right (coverage 0.95), a
// parameter fails this with probability P(X <= 7), X ~ Bin(10, 0.95):
// 1 - (0.95^10 + 10 0.95^9 0.05 + 45 0.95^8 0.05^2) = 1 - 0.9885 = 0.0115.
// Intervals half as wide as they should be (coverage 0.68) pass it with
// P(X >= 8 | 0.68) = 0.30 per parameter, about 0.03 for all three. The data
// noise is drawn from fixed seeds, so the test is deterministic.
#include "fit/coverage.hpp"

#include <gtest/gtest.h>

#include "fit/run.hpp"
#include "sim/simulator.hpp"

namespace tra::fit {
namespace {

TEST(Coverage, TheTrueValuesLieInsideThe95PercentIntervals) {
  CoverageSettings s;
  s.repetitions = 10;
  s.threads = 2;
  const CoverageResult r = RunCoverage(s);
  EXPECT_EQ(r.failed, 0);
  ASSERT_EQ(r.parameters.size(), 3u);
  for (const CoverageParameter& p : r.parameters) {
    EXPECT_GE(p.covered, 8) << p.name << ": " << p.covered << " of 10";
    EXPECT_EQ(p.flagged, 0) << p.name;
  }
}

TEST(Coverage, TheSyntheticDataAreTheTrueRunPlusNoiseAndTheStartIsPerturbed) {
  CoverageSettings s;
  std::vector<TrajectoryRow> rows;
  ASSERT_TRUE(Simulate(SyntheticTruth(s), [&](const TrajectoryRow& r) { rows.push_back(r); }).ok());
  const Problem a = SyntheticProblem(s, 0, rows), b = SyntheticProblem(s, 1, rows);
  ASSERT_TRUE(a.data);
  EXPECT_EQ(a.data->t.size(), 101u) << "every 10 ms over 1 s";
  EXPECT_EQ(a.data->t[5], rows[50].t);
  double sum = 0;
  for (size_t i = 0; i < a.data->t.size(); ++i) {
    const double e = a.data->columns[0].values[i] - rows[10 * i].phi;
    sum += e * e;
  }
  // The noise's sample standard deviation over 101 draws: 0.002 within 3 of its standard errors (0.002 / sqrt(202)).
  EXPECT_NEAR(std::sqrt(sum / 101), 0.002, 3 * 0.002 / std::sqrt(202.0));
  EXPECT_NE(a.data->columns[0].values[3], b.data->columns[0].values[3]) << "each repetition has its own noise";
  for (size_t j = 0; j < a.parameters.size(); ++j) {
    const double truth = j == 0 ? 1.25 : j == 1 ? 0.08 : -0.1;
    EXPECT_NE(a.parameters[j].start, truth);
    EXPECT_LE(std::fabs(a.parameters[j].start / truth - 1), 0.2);
  }
}

}  // namespace
}  // namespace tra::fit
