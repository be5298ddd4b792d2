// The names of a run's termination status (src/sim/result.cpp), as
// summary.json and runs.csv write them, and what a default result says.
#include "sim/result.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace tra {
namespace {

TEST(StatusName, EveryStatusHasItsName) {
  EXPECT_EQ(std::string(StatusName(Status::kOk)), "ok");
  EXPECT_EQ(std::string(StatusName(Status::kSolverFailure)), "solver_failure");
  EXPECT_EQ(std::string(StatusName(Status::kNonFinite)), "non_finite");
  EXPECT_EQ(std::string(StatusName(static_cast<Status>(99))), "?");
}

TEST(SimResult, ADefaultResultIsNoResult) {
  const SimResult r;
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(std::isnan(r.t_fail));
  EXPECT_TRUE(std::isnan(r.metrics.rmse_rad));
  EXPECT_FALSE(r.metrics.overshoot_pct.has_value());
  EXPECT_EQ(r.rows, 0);
}

}  // namespace
}  // namespace tra
