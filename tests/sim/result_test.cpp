// The names of a run's termination status (src/sim/result.cpp), as
// summary.json and runs.csv write them, and what a default result says.
#include "sim/result.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace tra {
namespace {

TEST(StatusName, EveryStatusHasItsName) {
  EXPECT_EQ(std::string(StatusName(Status::kOk)), "ok");
  EXPECT_EQ(std::string(StatusName(Status::kSolverFailure)), "solver_failure");
  EXPECT_EQ(std::string(StatusName(Status::kNonFinite)), "non_finite");
  EXPECT_EQ(std::string(StatusName(Status::kInvalidParameters)), "invalid_parameters");
  EXPECT_EQ(std::string(StatusName(Status::kNonFiniteMetric)), "non_finite_metric");
  EXPECT_EQ(std::string(StatusName(Status::kOutOfBounds)), "out_of_bounds");
  EXPECT_EQ(std::string(StatusName(Status::kError)), "error");
  EXPECT_EQ(std::string(StatusName(Status::kNotRun)), "not_run");
  EXPECT_EQ(std::string(StatusName(static_cast<Status>(99))), "?");
}

TEST(ParseStatus, ReadsBackEveryNameAndRefusesOthers) {
  for (Status s : {Status::kOk, Status::kSolverFailure, Status::kNonFinite, Status::kInvalidParameters,
                   Status::kNonFiniteMetric, Status::kOutOfBounds, Status::kError, Status::kNotRun})
    EXPECT_EQ(ParseStatus(StatusName(s)), s) << StatusName(s);
  EXPECT_THROW(ParseStatus("invalid"), std::invalid_argument);
  EXPECT_THROW(ParseStatus("OK"), std::invalid_argument);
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
