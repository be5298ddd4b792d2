// The 95 % intervals checked on synthetic data (src/fit/coverage.hpp): 40
// truths drawn in the box, each fitted at the defaults from a start 30 % off.
//
// Pass threshold (CoverageResult::Pass): every parameter's interval holds its
// truth in at least 90 % of the repetitions, 36 of 40. If the intervals are
// right (coverage 0.95), a parameter fails this with probability
// P(X <= 35 | X ~ Bin(40, 0.95)) = 0.048; intervals as narrow as a coverage
// of 0.80 pass it with P(X >= 36 | Bin(40, 0.8)) = 0.076. The data noise and
// the truths are drawn from fixed seeds, so the test is deterministic.
#include "fit/coverage.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "fit/run.hpp"
#include "sim/simulator.hpp"

namespace tra::fit {
namespace {

TEST(Coverage, TheTrueValuesLieInsideThe95PercentIntervalsAtTheDefaults) {
  CoverageSettings s;
  s.repetitions = 40;
  s.threads = 2;
  const CoverageResult r = RunCoverage(s);
  EXPECT_EQ(r.failed, 0);
  EXPECT_EQ(r.settings.fit.starts, FitOptions().starts) << "at the defaults";
  ASSERT_EQ(r.parameters.size(), 3u);
  for (const CoverageParameter& p : r.parameters) EXPECT_GE(p.covered, 36) << p.name << ": " << p.covered << " of 40";
  EXPECT_TRUE(r.Pass());
  // Each count recomputed from the repetitions' own intervals.
  for (size_t j = 0; j < 3; ++j) {
    long covered = 0;
    for (const CoverageRepetition& rep : r.repetitions)
      covered += rep.lower95[j] <= rep.truth[j] && rep.truth[j] <= rep.upper95[j];
    EXPECT_EQ(covered, r.parameters[j].covered) << r.parameters[j].name;
  }
}

TEST(Coverage, EachRepetitionHasItsOwnTruthInTheBoxAStart30PercentOffAndItsNoise) {
  CoverageSettings s;
  const std::vector<double> truth = DrawTruth(0);
  std::vector<TrajectoryRow> rows;
  ASSERT_TRUE(Simulate(SyntheticTruth(s, truth), [&](const TrajectoryRow& r) { rows.push_back(r); }).ok());
  const Problem a = SyntheticProblem(s, 0, rows);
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
  EXPECT_NE(DrawTruth(0), DrawTruth(1)) << "each repetition has its own truth";
  ASSERT_EQ(a.parameters.size(), 3u);
  for (size_t j = 0; j < a.parameters.size(); ++j) {
    const Parameter& p = a.parameters[j];
    EXPECT_GE(truth[j], p.lower);
    EXPECT_LE(truth[j], p.upper);
    const double off = std::fabs(p.start / truth[j] - 1);
    const bool clamped = p.start == p.lower || p.start == p.upper;
    EXPECT_TRUE(std::fabs(off - 0.3) < 1e-12 || clamped) << p.name << ": start " << p.start << ", truth " << truth[j];
  }
}

}  // namespace
}  // namespace tra::fit
