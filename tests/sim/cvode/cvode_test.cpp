// The CVODE wrapper (src/sim/cvode/cvode.cpp) on a problem with a known
// solution: both methods integrate it, stop times and roots come back as
// IntegratorReturn, root directions are checked against the number of root
// functions (any number of them), and every failure is a SolverError that
// names the call. The sanitizer build runs these for the handles' ownership
// (a failed construction frees what it had made).
#include "sim/cvode/cvode.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace tra {

// For gtest's messages.
void PrintTo(IntegratorReturn r, std::ostream* os) {
  *os << (r == IntegratorReturn::kSuccess ? "kSuccess" : r == IntegratorReturn::kStopTime ? "kStopTime" : "kRoot");
}
void PrintTo(Method m, std::ostream* os) { *os << (m == Method::kAdams ? "adams" : m == Method::kBdf ? "bdf" : "dopri5"); }

namespace {

constexpr double kPi = 3.14159265358979323846;

// x'' = -x from (1, 0): x = cos t. Root function i of the n in the user
// data is x - c_i, c_i = -0.95 + 0.1 i: x falls through c_i at acos(c_i) and
// rises through it at 2 pi - acos(c_i).
double Level(int i) { return -0.95 + 0.1 * i; }

int Rhs(double, N_Vector y, N_Vector ydot, void*) {
  const double* x = N_VGetArrayPointer(y);
  double* dx = N_VGetArrayPointer(ydot);
  dx[0] = x[1];
  dx[1] = -x[0];
  return 0;
}

int Roots(double, N_Vector y, double* g, void* data) {
  const int n = *static_cast<const int*>(data);
  const double x = N_VGetArrayPointer(y)[0];
  for (int i = 0; i < n; ++i) g[i] = x - Level(i);
  return 0;
}

class CvodeTest : public ::testing::TestWithParam<Method> {
 protected:
  SunContext context_;
};

TEST_P(CvodeTest, IntegratesToTheOutputAndTheStopTime) {
  CvodeIntegrator cv(context_, 2, 0, GetParam(), &Rhs, &Roots);
  cv.SetTolerances(1e-10, 1e-12);
  const double y0[2] = {1.0, 0.0};
  cv.Restart(0.0, y0);
  double t = 0;
  EXPECT_EQ(cv.Advance(1.0, t), IntegratorReturn::kSuccess);
  EXPECT_EQ(t, 1.0);
  EXPECT_NEAR(cv.state()[0], std::cos(1.0), 1e-7);
  cv.SetStopTime(2.0);
  EXPECT_EQ(cv.Advance(3.0, t), IntegratorReturn::kStopTime);
  EXPECT_EQ(t, 2.0);
  EXPECT_NEAR(cv.state()[0], std::cos(2.0), 1e-7);
  EXPECT_GT(cv.Stats().steps, 10);
  // One step at a time.
  EXPECT_EQ(cv.Step(3.0, t), IntegratorReturn::kSuccess);
  EXPECT_GT(t, 2.0);
}

TEST_P(CvodeTest, MoreRootFunctionsThanSixteen) {
  // 20 root functions; with directions all falling, the first one reported
  // is the highest level, c_19 = 0.95, at acos(0.95).
  int n = 20;
  CvodeIntegrator cv(context_, 2, n, GetParam(), &Rhs, &Roots);
  cv.SetUserData(&n);
  cv.SetTolerances(1e-10, 1e-12);
  const std::vector<int> falling(20, -1);
  cv.SetRootDirections(falling.data(), n);
  const double y0[2] = {1.0, 0.0};
  cv.Restart(0.0, y0);
  cv.SetStopTime(10.0);
  double t = 0;
  ASSERT_EQ(cv.Advance(10.0, t), IntegratorReturn::kRoot);
  std::vector<int> found(20);
  cv.RootsFound(found.data());
  for (int i = 0; i < n; ++i) EXPECT_EQ(found[i] != 0, i == 19) << "root function " << i;
  EXPECT_NEAR(t, std::acos(Level(19)), 1e-7);
  // Rising only: x falls to -1 at pi first, so none rises before pi; then
  // the lowest level, c_0 = -0.95, at 2 pi - acos(-0.95).
  const std::vector<int> rising(20, +1);
  cv.SetRootDirections(rising.data(), n);
  const double y_root[2] = {cv.state()[0], cv.state()[1]};
  cv.Restart(t, y_root);
  cv.SetStopTime(10.0);
  ASSERT_EQ(cv.Advance(10.0, t), IntegratorReturn::kRoot);
  cv.RootsFound(found.data());
  for (int i = 0; i < n; ++i) EXPECT_EQ(found[i] != 0, i == 0) << "root function " << i;
  EXPECT_NEAR(t, 2 * kPi - std::acos(Level(0)), 1e-7);
  EXPECT_EQ(cv.Stats().reinits, 1);
}

TEST_P(CvodeTest, RootDirectionsOfAnotherCountAreRefused) {
  int n = 3;
  CvodeIntegrator cv(context_, 2, n, GetParam(), &Rhs, &Roots);
  const int four[4] = {1, 1, 1, 1};
  try {
    cv.SetRootDirections(four, 4);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("4 directions given for 3 root functions"), std::string::npos) << e.what();
  }
  EXPECT_THROW(cv.SetRootDirections(four, 2), std::invalid_argument);
  EXPECT_NO_THROW(cv.SetRootDirections(four, 3));
}

TEST_P(CvodeTest, AFailedSetUpThrowsAndFreesWhatItMade) {
  // Root functions without a function: CVodeRootInit refuses it after every
  // handle has been created; they are freed on the way out (the sanitizer
  // build would report a leak).
  try {
    CvodeIntegrator cv(context_, 2, 2, GetParam(), &Rhs, nullptr);
    FAIL() << "accepted";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("CVodeRootInit failed with CV_ILL_INPUT"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CvodeIntegrator(context_, 2, -1, GetParam(), &Rhs, &Roots), SolverError);
}

TEST_P(CvodeTest, AFailingStepIsASolverErrorAtItsTime) {
  CvodeIntegrator cv(context_, 2, 0, GetParam(), &Rhs, &Roots);
  cv.SetTolerances(1e-300, 1e-300);  // too much accuracy requested
  const double y0[2] = {1.0, 0.0};
  cv.Restart(0.0, y0);
  double t = 0;
  try {
    cv.Advance(1.0, t);
    FAIL() << "no error";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("CVode failed with"), std::string::npos) << e.what();
    EXPECT_EQ(e.t(), t);
  }
}

INSTANTIATE_TEST_SUITE_P(AdamsAndBdf, CvodeTest, ::testing::Values(Method::kAdams, Method::kBdf),
                         [](const ::testing::TestParamInfo<Method>& info) {
                           return std::string(info.param == Method::kAdams ? "Adams" : "Bdf");
                         });

TEST(CvodeIntegrator, RunsAdamsOrBdfOnly) {
  SunContext context;
  EXPECT_THROW(CvodeIntegrator(context, 2, 0, Method::kDopri5, &Rhs, &Roots), SolverError);
}

}  // namespace
}  // namespace tra
