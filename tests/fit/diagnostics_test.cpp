// The residual diagnostics against hand computations: the lag-1
// autocorrelation and the Wald-Wolfowitz runs test of two sign patterns of
// eight values (four of each sign: mu = 2 * 4 * 4 / 8 + 1 = 5 runs expected,
// variance (mu - 1)(mu - 2) / (n - 1) = 12 / 7), and the split of the
// row-major residuals into the data's columns (a missing value skipped).
#include "fit/diagnostics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tra::fit {
namespace {

TEST(Diagnostics, AlternatingSignsAreTooManyRunsAndANegativeAutocorrelation) {
  const std::vector<double> z = {1, -1, 1, -1, 1, -1, 1, -1};
  EXPECT_DOUBLE_EQ(Lag1Autocorrelation(z), -7.0 / 8);  // mean 0: sum z_i z_i+1 = -7 over sum z^2 = 8
  const RunsTest t = WaldWolfowitz(z);
  EXPECT_EQ(t.positive, 4);
  EXPECT_EQ(t.negative, 4);
  EXPECT_EQ(t.runs, 8);
  EXPECT_DOUBLE_EQ(t.expected, 5);
  const double zz = 3 / std::sqrt(12.0 / 7);
  EXPECT_NEAR(t.z, zz, 1e-12);
  EXPECT_NEAR(t.p_value, std::erfc(zz / std::sqrt(2.0)), 1e-12);
  EXPECT_NEAR(t.p_value, 0.02195, 1e-4) << "two-sided normal tail at z = 2.291";
}

TEST(Diagnostics, OneBlockOfEachSignIsTooFewRunsAndAPositiveAutocorrelation) {
  const std::vector<double> z = {1, 1, 1, 1, -1, -1, -1, -1};
  EXPECT_DOUBLE_EQ(Lag1Autocorrelation(z), 5.0 / 8);
  const RunsTest t = WaldWolfowitz(z);
  EXPECT_EQ(t.runs, 2);
  EXPECT_NEAR(t.z, -3 / std::sqrt(12.0 / 7), 1e-12);
  EXPECT_TRUE(std::isnan(WaldWolfowitz({1, 1, 1, -1}).p_value)) << "fewer than two of a sign";
  EXPECT_TRUE(std::isnan(Lag1Autocorrelation({2, 2, 2, 2}))) << "no spread";
}

TEST(Diagnostics, ResidualsAreSplitIntoTheDataColumnsInTimeOrder) {
  Problem problem;
  DataSet d;
  d.t = {0, 1, 2};
  d.lines = {0, 0, 0};
  d.columns = {{FindColumn("phi"), {0, 0, 0}, 3}, {FindColumn("l_m"), {0, NAN, 0}, 2}};
  problem.data = d;
  // Row-major: phi(0), l_m(0), phi(1), phi(2), l_m(2), then a target's residual.
  const std::vector<ColumnDiagnostics> diag = ResidualDiagnostics(problem, {1, 10, 2, 3, 20, 99});
  ASSERT_EQ(diag.size(), 2u);
  EXPECT_EQ(diag[0].column, "phi");
  EXPECT_EQ(diag[0].values, 3);
  EXPECT_EQ(diag[1].values, 2);
  // phi: 1, 2, 3: mean 2, sum (z_i - 2)(z_i+1 - 2) = 0, sum (z - 2)^2 = 2.
  EXPECT_DOUBLE_EQ(diag[0].lag1_autocorrelation, 0.0);
  EXPECT_TRUE(std::isnan(diag[1].lag1_autocorrelation)) << "two values";
}

}  // namespace
}  // namespace tra::fit
