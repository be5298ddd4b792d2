// The metrics of docs/model.md section 6 (src/metrics/metrics.cpp) on short
// hand-made row sequences whose answers are worked out in the comments. All
// inputs are dyadic (0.25, 2.75, ...) or chosen so that every operation of the
// accumulator is exact, so the answers are compared exactly.
#include "metrics/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "model/params.hpp"

namespace tra {
namespace {

// A row with the fields the metrics read: t, phi (the true angle), phi_ref,
// u_cmd (the controller's output) and u (the applied input). phi_meas is set
// far off, so a metric that used the measurement would be seen.
TrajectoryRow Row(double t, double phi, double phi_ref, double u_cmd, double u) {
  TrajectoryRow r;
  r.t = t;
  r.phi = phi;
  r.phi_ref = phi_ref;
  r.phi_meas = phi + 100.0;
  r.u_cmd = u_cmd;
  r.u = u;
  return r;
}

Metrics Accumulate(const Params& p, double phi0, const std::vector<TrajectoryRow>& rows) {
  MetricsAccumulator acc(p, phi0);
  for (const TrajectoryRow& r : rows) acc.Add(r);
  return acc.Finish();
}

// Sampled, Ts = 0.25 s, u_max = 3, constant reference 0 rad.
Params Sampled() {
  Params p;
  p.controller.sample_time = 0.25;
  p.actuator.u_max = 3.0;
  p.reference.type = ReferenceType::kConstant;
  p.reference.value_deg = 0.0;
  return p;
}

// Constant reference phi_d = 0 rad from phi(0) = phi0, angles only.
Metrics Response(double phi0, const std::vector<double>& phi) {
  std::vector<TrajectoryRow> rows;
  for (size_t k = 0; k < phi.size(); ++k) rows.push_back(Row(0.25 * static_cast<double>(k), phi[k], 0.0, 0.0, 0.0));
  return Accumulate(Sampled(), phi0, rows);
}

TEST(MetricsAccumulator, SampledInputMetricsCountEveryHeldCommandButTheLast) {
  // k  t     u_cmd  u      held on [t_k, t_k+1)?
  // 0  0     1.5    1.5    yes
  // 1  0.25  -2.5   -2.5   yes
  // 2  0.5   -3     -3     yes   |u_cmd| = u_max exactly: saturated
  // 3  0.75  3      3      yes   |u_cmd| = u_max exactly: saturated
  // 4  1     10     3      no: the last row's command acts after the run
  const std::vector<TrajectoryRow> rows = {Row(0.0, 0, 0, 1.5, 1.5), Row(0.25, 0, 0, -2.5, -2.5),
                                           Row(0.5, 0, 0, -3.0, -3.0), Row(0.75, 0, 0, 3.0, 3.0),
                                           Row(1.0, 0, 0, 10.0, 3.0)};
  const Metrics m = Accumulate(Sampled(), 0.0, rows);
  // effort = sum_{k<4} u_k^2 Ts = (2.25 + 6.25 + 9 + 9) * 0.25 = 26.5 * 0.25
  // (sum_{k>=1}: 8.3125; all rows: 8.875).
  EXPECT_DOUBLE_EQ(m.effort, 6.625);
  // tv_u = |-2.5 - 1.5| + |-3 + 2.5| + |3 + 3| + |3 - 3| = 4 + 0.5 + 6 + 0.
  EXPECT_DOUBLE_EQ(m.tv_u, 10.5);
  // max_abs_u over all rows k = 0..N of the applied input (not u_cmd = 10).
  EXPECT_DOUBLE_EQ(m.max_abs_u, 3.0);
  // Saturated: k = 2 and k = 3 (at the limit counts), each held Ts:
  // 2 * 0.25 / t_N = 0.5 / 1 (counting the last row's 10 too would give
  // 0.75; a strict |u_cmd| > u_max, 0).
  EXPECT_DOUBLE_EQ(m.saturated_fraction, 0.5);
  EXPECT_DOUBLE_EQ(m.rmse_rad, 0.0);
}

TEST(MetricsAccumulator, ACommandJustBelowTheLimitIsNotSaturated) {
  // One held command of 2.75 < 3 and one of exactly -3, over t_N = 0.5:
  // 1 * 0.25 / 0.5.
  const std::vector<TrajectoryRow> rows = {Row(0.0, 0, 0, 2.75, 2.75), Row(0.25, 0, 0, -3.0, -3.0),
                                           Row(0.5, 0, 0, 0.0, 0.0)};
  EXPECT_DOUBLE_EQ(Accumulate(Sampled(), 0.0, rows).saturated_fraction, 0.5);
}

TEST(MetricsAccumulator, ContinuousEffortAndSaturationAreTheIntegralsSet) {
  Params p = Sampled();
  p.controller.sample_time = 0.0;
  p.sim.output_dt = 0.25;
  MetricsAccumulator acc(p, 0.0);
  // The rows' commands are at the limit: in continuous mode they count for
  // nothing; effort and saturation are the integrator's integrals.
  acc.Add(Row(0.0, 0, 0, 5.0, 3.0));
  acc.Add(Row(0.25, 0, 0, -1.0, -1.0));
  acc.Add(Row(0.5, 0, 0, 4.0, 3.0));
  acc.SetIntegrals(1.5, 0.125, 0.5);
  const Metrics m = acc.Finish();
  EXPECT_DOUBLE_EQ(m.effort, 1.5);
  // 0.125 s of 0.5 s.
  EXPECT_DOUBLE_EQ(m.saturated_fraction, 0.25);
  // tv_u and max_abs_u still come from the rows: |-1 - 3| + |3 + 1|; max |u| = 3.
  EXPECT_DOUBLE_EQ(m.tv_u, 8.0);
  EXPECT_DOUBLE_EQ(m.max_abs_u, 3.0);
  // The duration is the one given with the integrals (the simulator gives the
  // last row's time): 0.125 s of 0.25 s.
  acc.SetIntegrals(1.5, 0.125, 0.25);
  EXPECT_DOUBLE_EQ(acc.Finish().saturated_fraction, 0.5);
}

TEST(MetricsAccumulator, RmseIsOfTheTrueAngleInRadiansAndDegrees) {
  // A cosine reference: phi_ref changes from row to row. Errors phi - phi_ref
  // = 2, 2, 1, 0 (phi_meas is 100 rad off and not used):
  // sqrt((4 + 4 + 1 + 0) / 4) = sqrt(2.25) = 1.5 rad.
  Params p = Sampled();
  p.reference.type = ReferenceType::kCosine;
  const std::vector<TrajectoryRow> rows = {Row(0.0, 2.5, 0.5, 0, 0), Row(0.25, 2.25, 0.25, 0, 0),
                                           Row(0.5, 0.75, -0.25, 0, 0), Row(0.75, -0.5, -0.5, 0, 0)};
  const Metrics m = Accumulate(p, 2.5, rows);
  EXPECT_DOUBLE_EQ(m.rmse_rad, 1.5);
  // 1.5 * 180 / pi = 85.943669269623484... (the double nearest it, 4 ulp).
  EXPECT_DOUBLE_EQ(m.rmse_deg, 85.94366926962348);
  // Overshoot and settling are defined for a constant reference only.
  EXPECT_FALSE(m.overshoot_pct.has_value());
  EXPECT_FALSE(m.settling_time.has_value());
  EXPECT_FALSE(m.settled.has_value());
}

TEST(MetricsAccumulator, OvershootAndSettlingOfAConstantReference) {
  // phi_d = 0 from phi(0) = -1: span |phi_d - phi(0)| = 1, band 0.02 * 1.
  // t     phi    past phi_d   |e| > 0.02?
  // 0     -1     -            yes
  // 0.25  0.25   0.25         yes  <- last time outside
  // 0.5   -0.02  -            no: exactly on the band is inside
  // 0.75  0.01   0.01         no
  const Metrics m = Response(-1.0, {-1.0, 0.25, -0.02, 0.01});
  ASSERT_TRUE(m.overshoot_pct.has_value());
  ASSERT_TRUE(m.settling_time.has_value());
  EXPECT_DOUBLE_EQ(*m.overshoot_pct, 25.0);  // 100 * 0.25 / 1
  EXPECT_DOUBLE_EQ(*m.settling_time, 0.25);  // a band test |e| >= 0.02 would give 0.5
  EXPECT_TRUE(*m.settled);
}

TEST(MetricsAccumulator, OvershootIsMeasuredTowardTheReferenceFromEitherSide) {
  // From above: phi_d = 0 from phi(0) = +1; -0.5 is past phi_d by 0.5: 50 %.
  EXPECT_DOUBLE_EQ(*Response(1.0, {1.0, -0.5, 0.0}).overshoot_pct, 50.0);
  // The same -0.5 approached from below is no overshoot (and +0.5 from above).
  EXPECT_DOUBLE_EQ(*Response(-1.0, {-1.0, -0.5, 0.0}).overshoot_pct, 0.0);
  EXPECT_DOUBLE_EQ(*Response(1.0, {1.0, 0.5, 0.0}).overshoot_pct, 0.0);
}

TEST(MetricsAccumulator, NoOvershootForAMonotoneApproachOrAnExcursionAway) {
  // Monotone from below: never past phi_d = 0. Last |e| > 0.02 at t = 0.5 (0.1).
  const Metrics monotone = Response(-1.0, {-1.0, -0.5, -0.1, -0.01});
  EXPECT_DOUBLE_EQ(*monotone.overshoot_pct, 0.0);
  EXPECT_DOUBLE_EQ(*monotone.settling_time, 0.5);
  // An excursion on the other side, away from phi_d (below phi(0) = -1), is
  // not an overshoot.
  EXPECT_DOUBLE_EQ(*Response(-1.0, {-1.0, -1.5, -0.5, 0.0}).overshoot_pct, 0.0);
}

TEST(MetricsAccumulator, ARunThatNeverSettlesHasNoSettlingTime) {
  // Outside the band at the last row: the run has not settled, so it has no settling time (reporting the
  // end of the run, 0.75, would make "never" look like "at the last sample").
  const Metrics m = Response(-1.0, {-1.0, -0.5, 0.5, -0.5});
  ASSERT_TRUE(m.settled.has_value());
  EXPECT_FALSE(*m.settled);
  EXPECT_FALSE(m.settling_time.has_value());
  EXPECT_DOUBLE_EQ(*m.overshoot_pct, 50.0);
  // Back inside the band at the last row: settled, at the last exit.
  const Metrics late = Response(-1.0, {-1.0, -0.5, 0.5, 0.0});
  EXPECT_TRUE(*late.settled);
  EXPECT_DOUBLE_EQ(*late.settling_time, 0.5);
}

TEST(MetricsAccumulator, NoSpanNoOvershootOrSettling) {
  // phi(0) = phi_d: |phi_d - phi(0)| = 0, the percentages are undefined.
  const Metrics m = Response(0.0, {0.0, 0.5, 0.0});
  EXPECT_FALSE(m.overshoot_pct.has_value());
  EXPECT_FALSE(m.settling_time.has_value());
  EXPECT_FALSE(m.settled.has_value());
}

TEST(MetricsAccumulator, NoRowsIsUnsetAndOneRowHasNoDuration) {
  const Metrics none = Accumulate(Sampled(), -1.0, {});
  EXPECT_TRUE(std::isnan(none.rmse_rad));
  EXPECT_TRUE(std::isnan(none.rmse_deg));
  EXPECT_TRUE(std::isnan(none.effort));
  EXPECT_TRUE(std::isnan(none.tv_u));
  EXPECT_TRUE(std::isnan(none.max_abs_u));
  EXPECT_TRUE(std::isnan(none.saturated_fraction));
  EXPECT_FALSE(none.overshoot_pct.has_value());
  EXPECT_FALSE(none.settling_time.has_value());
  // One row at t = 0, saturated: nothing is held yet, so no effort and no
  // saturated time, and the fraction of a zero duration is 0.
  const Metrics one = Accumulate(Sampled(), -1.0, {Row(0.0, -1.0, 0.0, 4.0, 3.0)});
  EXPECT_DOUBLE_EQ(one.effort, 0.0);
  EXPECT_DOUBLE_EQ(one.tv_u, 0.0);
  EXPECT_DOUBLE_EQ(one.max_abs_u, 3.0);
  EXPECT_DOUBLE_EQ(one.saturated_fraction, 0.0);
  EXPECT_DOUBLE_EQ(one.rmse_rad, 1.0);
  EXPECT_FALSE(*one.settled);  // outside the band at its only row
  EXPECT_FALSE(one.settling_time.has_value());
}

}  // namespace
}  // namespace tra
