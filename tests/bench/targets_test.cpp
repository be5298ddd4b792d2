#include "bench/targets.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tra::bench {
namespace {

TEST(TargetsTest, AtMostIncludesTheLimitUnderDoesNot) {
  EXPECT_EQ(Verdict(3.0, 3.0, Bound::kAtMost), "yes");
  EXPECT_EQ(Verdict(3.01, 3.0, Bound::kAtMost), "**no**");
  EXPECT_EQ(Verdict(30.0, 30.0, Bound::kUnder), "**no**");
  EXPECT_EQ(Verdict(29.9, 30.0, Bound::kUnder), "yes");
}

TEST(TargetsTest, AFigureNotMeasuredIsNotMet) {
  EXPECT_EQ(Verdict(NAN, 3.0, Bound::kAtMost), "n/a");
  EXPECT_EQ(Verdict(INFINITY, 3.0, Bound::kAtMost), "n/a");
  EXPECT_FALSE(Meets(NAN, 3.0, Bound::kAtMost));
  EXPECT_EQ(Verdict(NAN, 1.0, 3.0, Bound::kAtMost), "n/a");
}

TEST(TargetsTest, TwoClocksSayWhichMet) {
  EXPECT_EQ(Verdict(2.0, 2.5, 3.0, Bound::kAtMost), "yes");
  EXPECT_EQ(Verdict(3.5, 2.5, 3.0, Bound::kAtMost), "only by one clock");
  EXPECT_EQ(Verdict(2.5, 3.5, 3.0, Bound::kAtMost), "only by one clock");
  EXPECT_EQ(Verdict(3.5, 3.5, 3.0, Bound::kAtMost), "**no**");
  EXPECT_EQ(Verdict(1.9e-3, 2.0e-3, 2e-3, Bound::kUnder), "only by one clock");
}

TEST(TargetsTest, PerSimulationCountsEveryControllerOfEveryRun) {
  // 300 runs x 2 controllers = 600 simulations in 1.8 s: 3 ms each.
  EXPECT_DOUBLE_EQ(PerSimulation(1.8, 300, 2), 3e-3);
  EXPECT_DOUBLE_EQ(PerSimulation(1.8, 300, 1), 6e-3);
  EXPECT_TRUE(std::isnan(PerSimulation(1.8, 0, 2)));
  EXPECT_TRUE(std::isnan(PerSimulation(1.8, 300, 0)));
  EXPECT_TRUE(std::isnan(PerSimulation(NAN, 300, 2)));
}

}  // namespace
}  // namespace tra::bench
