// Exceedance curves from the sketch against counts by brute force.
#include "montecarlo/exceedance.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace tra::montecarlo {
namespace {

TEST(ExceedanceTest, CurveCountsTheValuesAboveEachThreshold) {
  const std::vector<double> values = {0.5, 1.0, 1.0, 2.0, 4.0, 8.0, 0.0, 3.0};
  QuantileSketch sketch(1e-3);
  for (double v : values) sketch.Add(v);
  const auto curve = ExceedanceCurve(sketch);
  ASSERT_FALSE(curve.empty());
  EXPECT_EQ(curve.front().p, 1.0);
  EXPECT_EQ(curve.back().p, 0.0);
  for (double x : {-1.0, 0.0, 0.7, 1.0, 1.5, 2.0, 3.5, 7.9, 8.0, 9.0}) {
    double above = 0;
    for (double v : values) above += v > x;
    EXPECT_DOUBLE_EQ(ExceedanceAt(curve, x), above / values.size()) << x;
  }
  for (const auto& point : curve) {
    EXPECT_LE(point.lo, point.p);
    EXPECT_GE(point.hi, point.p);
  }
}

// Faults fail every requirement: they count as above at every threshold.
TEST(ExceedanceTest, RunsAlwaysAboveRaiseTheWholeCurve) {
  QuantileSketch sketch(1e-3);
  for (double v : {1.0, 2.0, 3.0}) sketch.Add(v);
  const auto curve = ExceedanceCurve(sketch, 1);
  EXPECT_DOUBLE_EQ(ExceedanceAt(curve, 2.5), 2.0 / 4.0);
  EXPECT_DOUBLE_EQ(ExceedanceAt(curve, 10.0), 1.0 / 4.0);
  double lo, hi;
  WilsonInterval(1, 4, kZ95, lo, hi);
  EXPECT_DOUBLE_EQ(curve.back().lo, lo);
  EXPECT_DOUBLE_EQ(curve.back().hi, hi);
  EXPECT_TRUE(ExceedanceCurve(QuantileSketch(1e-3)).empty());
}

}  // namespace
}  // namespace tra::montecarlo
