// The explicit integrator of src/sim/dopri5 on problems with known
// solutions: its accuracy follows the tolerance, a stop time is landed on
// exactly, roots are located to the resolution of t with CVODE's direction
// and start-at-zero rules, the continuous extension is of 4th order, and the
// failures are reported.
#include "sim/dopri5.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "sim/integrator.hpp"

namespace tra {
namespace {

// Harmonic oscillator x'' = -x from (1, 0): x = cos t, v = -sin t; and two
// decaying states, y' = -y, z' = -2 z from 1 (N = 4 as in sampled mode).
// Roots: slot 0 = x (zeros at pi/2 + k pi), slot 1 = v - 0.5 (rising at
// 7 pi / 6, falling at 11 pi / 6), slot 2 = y - 0.5 (falling at ln 2).
struct Problem {
  double omega = 1.0;
  long calls = 0;
};

void Field(double, const double* x, double* dx, void* data) {
  auto& p = *static_cast<Problem*>(data);
  ++p.calls;
  dx[0] = x[1];
  dx[1] = -p.omega * p.omega * x[0];
  dx[2] = -x[2];
  dx[3] = -2 * x[3];
}

void Roots(double, const double* x, double* g, void*) {
  g[0] = x[0];
  g[1] = x[1] - 0.5;
  g[2] = x[2] - 0.5;
}

constexpr double kPi = 3.14159265358979323846;

class Dopri5Test : public ::testing::Test {
 protected:
  Dopri5Test() : integrator_(3, &Field, &Roots) {
    integrator_.SetUserData(&problem_);
    const int none[3] = {0, 0, 0};
    integrator_.SetRootDirections(none, 3);
  }
  void Start(double rtol, double atol) {
    integrator_.ResetStats();
    integrator_.SetTolerances(rtol, atol);
    const double y0[4] = {1.0, 0.0, 1.0, 1.0};
    integrator_.Restart(0.0, y0);
  }
  // The global error of x at t = 10 at the given tolerance, without roots.
  double ErrorAt10(double rtol) {
    Dopri5Integrator<4> quiet(0, &Field, &Roots);
    quiet.SetUserData(&problem_);
    quiet.SetTolerances(rtol, rtol * 1e-2);
    const double y0[4] = {1.0, 0.0, 1.0, 1.0};
    quiet.Restart(0.0, y0);
    double t = 0;
    EXPECT_EQ(quiet.Advance(10.0, t), IntegratorReturn::kStopTime);
    EXPECT_EQ(t, 10.0);
    return std::fabs(quiet.state()[0] - std::cos(10.0));
  }

  Problem problem_;
  Dopri5Integrator<4> integrator_;
};

TEST_F(Dopri5Test, ErrorFollowsTheTolerance) {
  const double e4 = ErrorAt10(1e-4), e7 = ErrorAt10(1e-7), e10 = ErrorAt10(1e-10);
  EXPECT_LT(e4, 1e-2);
  EXPECT_LT(e7, 1e-5);
  EXPECT_LT(e10, 1e-8);
  // Tighter tolerance, smaller error, by at least two orders per three of rtol.
  EXPECT_LT(e7, e4 / 100);
  EXPECT_LT(e10, e7 / 100);
}

TEST_F(Dopri5Test, LandsOnEveryStopTimeAndKeepsTheStepAcrossThem) {
  Dopri5Integrator<4> quiet(0, &Field, &Roots);
  quiet.SetUserData(&problem_);
  quiet.SetTolerances(1e-9, 1e-11);
  const double y0[4] = {1.0, 0.0, 1.0, 1.0};
  quiet.Restart(0.0, y0);
  const double ts = 1e-3;
  double t = 0;
  for (int k = 1; k <= 2000; ++k) {
    quiet.SetStopTime(k * ts);
    ASSERT_EQ(quiet.Advance(k * ts, t), IntegratorReturn::kStopTime);
    ASSERT_EQ(t, k * ts);  // exactly, not to within roundoff
  }
  EXPECT_NEAR(quiet.state()[0], std::cos(2.0), 1e-9);
  const SolverStats s = quiet.Stats();
  // On this smooth field 1 ms is far below the step the tolerance allows:
  // one step per interval, six field evaluations each (FSAL), one at the
  // start and one for the first step's estimate.
  EXPECT_EQ(s.steps, 2000);
  EXPECT_EQ(s.rhs_evals, 6 * 2000 + 2);
  EXPECT_EQ(s.err_test_fails, 0);
  EXPECT_EQ(s.reinits, 0);
}

TEST_F(Dopri5Test, LocatesARootToTheResolutionOfT) {
  Start(1e-8, 1e-10);
  // Rising crossings only: slot 2 (exp(-t) - 0.5) falls at ln 2 and is not
  // reported; slot 1 (-sin t - 0.5) rises through zero at 7 pi / 6; slot 0
  // (cos t) rises at 3 pi / 2.
  const int dirs[3] = {+1, +1, +1};
  integrator_.SetRootDirections(dirs, 3);
  double t = 0;
  integrator_.SetStopTime(10.0);
  int found[3];
  ASSERT_EQ(integrator_.Advance(10.0, t), IntegratorReturn::kRoot);
  integrator_.RootsFound(found);
  EXPECT_EQ(found[0], 0);
  EXPECT_EQ(found[1], 1);
  EXPECT_EQ(found[2], 0);
  EXPECT_NEAR(t, 7 * kPi / 6, 1e-8);
  EXPECT_NEAR(integrator_.state()[1], 0.5, 1e-8);
  // Stepping on without a restart is refused.
  EXPECT_THROW(integrator_.Step(10.0, t), SolverError);
  // Restart from the root; the next root is slot 0 rising at 3 pi / 2.
  const double y_root[4] = {integrator_.state()[0], integrator_.state()[1], integrator_.state()[2],
                            integrator_.state()[3]};
  integrator_.Restart(t, y_root);
  integrator_.SetStopTime(10.0);
  ASSERT_EQ(integrator_.Advance(10.0, t), IntegratorReturn::kRoot);
  integrator_.RootsFound(found);
  EXPECT_EQ(found[0], 1);
  EXPECT_NEAR(t, 3 * kPi / 2, 1e-8);
  EXPECT_EQ(integrator_.Stats().reinits, 1);
}

TEST_F(Dopri5Test, FallingRootAndDirectionFilter) {
  Start(1e-9, 1e-11);
  const int falling[3] = {-1, -1, -1};
  integrator_.SetRootDirections(falling, 3);
  integrator_.SetStopTime(10.0);
  double t = 0;
  int found[3];
  // y = exp(-t) falls through 0.5 at ln 2 ~ 0.693, before x = cos t at pi / 2.
  ASSERT_EQ(integrator_.Advance(10.0, t), IntegratorReturn::kRoot);
  integrator_.RootsFound(found);
  EXPECT_EQ(found[2], -1);
  EXPECT_EQ(found[0], 0);
  EXPECT_NEAR(t, std::log(2.0), 1e-9);
}

TEST_F(Dopri5Test, ARootFunctionAtZeroAtTheStartIsNotAnEvent) {
  Start(1e-9, 1e-11);
  // Slot 0 either way; slot 1 only falling (at 11 pi / 6); slot 2 only
  // rising (y decays from 1 and never rises).
  const int dirs[3] = {0, -1, +1};
  integrator_.SetRootDirections(dirs, 3);
  // Restart exactly on a zero of slot 0 (x = 0 at t = pi / 2, v = -1).
  const double on_zero[4] = {0.0, -1.0, 1.0, 1.0};
  integrator_.Restart(kPi / 2, on_zero);
  integrator_.SetStopTime(10.0);
  double t = 0;
  // The next zero of x is at 3 pi / 2, not at the start.
  ASSERT_EQ(integrator_.Advance(10.0, t), IntegratorReturn::kRoot);
  int found[3];
  integrator_.RootsFound(found);
  EXPECT_EQ(found[0], 1);
  EXPECT_NEAR(t, 3 * kPi / 2, 1e-8);
}

TEST_F(Dopri5Test, ContinuousExtensionIsFourthOrder) {
  // One step of h from (1, 0); the error of the extension inside the step
  // against cos falls by at least 2^5 = 32 when h halves (local error
  // O(h^5); on this linear field it is one order better).
  auto mid_error = [&](double h) {
    Dopri5Integrator<4> one(0, &Field, &Roots);
    one.SetUserData(&problem_);
    one.SetTolerances(1e3, 1e3);  // accept any step
    const double y0[4] = {1.0, 0.0, 1.0, 1.0};
    one.Restart(0.0, y0);
    one.SetStopTime(h);
    double t = 0;
    EXPECT_EQ(one.Step(h, t), IntegratorReturn::kStopTime);
    double x[4];
    one.Interpolate(0.3 * h, x);
    return std::fabs(x[0] - std::cos(0.3 * h));
  };
  const double e1 = mid_error(0.4), e2 = mid_error(0.2), e3 = mid_error(0.1);
  EXPECT_GT(e1 / e2, 28.0);
  EXPECT_GT(e2 / e3, 28.0);
  EXPECT_GT(e1, 1e-12);  // a real error, not roundoff
}

TEST_F(Dopri5Test, ReportsAFieldThatBlowsUp) {
  // A NaN in the field: every step is rejected until the step size falls
  // below the resolution of t, then a SolverError names the integrator.
  auto nan_field = [](double, const double*, double* dx, void*) {
    for (int i = 0; i < 4; ++i) dx[i] = std::nan("");
  };
  Dopri5Integrator<4> bad(0, nan_field, &Roots);
  bad.SetTolerances(1e-6, 1e-8);
  const double y0[4] = {1.0, 0.0, 1.0, 1.0};
  bad.Restart(0.0, y0);
  bad.SetStopTime(1.0);
  double t = 0;
  try {
    bad.Advance(1.0, t);
    FAIL() << "no error";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("dopri5"), std::string::npos) << e.what();
  }
}

TEST_F(Dopri5Test, RefusesRootDirectionsOfAnotherCount) {
  const int four[4] = {0, 0, 0, 0};
  EXPECT_THROW(integrator_.SetRootDirections(four, 4), std::invalid_argument);
  EXPECT_THROW(integrator_.SetRootDirections(four, 2), std::invalid_argument);
  EXPECT_THROW(Dopri5Integrator<4>(Dopri5Integrator<4>::kMaxRoots + 1, &Field, &Roots), SolverError);
}

TEST_F(Dopri5Test, RefusesAStopTimeBehind) {
  Start(1e-6, 1e-8);
  EXPECT_THROW(integrator_.SetStopTime(0.0), SolverError);
  EXPECT_THROW(integrator_.SetStopTime(-1.0), SolverError);
}

}  // namespace
}  // namespace tra
