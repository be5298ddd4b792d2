// The expansion of src/sim/near_angle.hpp against libm's sin and cos: along
// slow and fast trajectories and at every offset up to the radius, the values
// agree to a few units in the last place of 1; an angle beyond the radius is
// computed by libm and becomes the centre.
#include "sim/near_angle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace tra {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// A few units in the last place of 1: what rounding in the polynomials and
// in the two products leaves; a term missing from either polynomial leaves
// at least (1/32)^6 / 720 = 1.3e-12.
constexpr double kTolerance = 4 * kEps;

struct Worst {
  double sin = 0, cos = 0;
  void Add(const Angle& a) {
    sin = std::fmax(sin, std::fabs(a.sin - std::sin(a.phi)));
    cos = std::fmax(cos, std::fabs(a.cos - std::cos(a.phi)));
  }
};

TEST(NearAnglesTest, EveryOffsetUpToTheRadiusAgreesWithLibm) {
  const double centres[] = {0.0, -0.17453292519943295, 0.5, 1.5707963267948966, -3.0, 3.141592653589793, 20.0};
  for (const double c : centres) {
    NearAngles near;
    const Angle first = near.Of(c);
    EXPECT_EQ(first.sin, std::sin(c));
    EXPECT_EQ(first.cos, std::cos(c));
    Worst worst;
    constexpr int kPoints = 20000;
    for (int i = -kPoints; i <= kPoints; ++i) {
      const double phi = c + NearAngles::kRadius * i / kPoints;
      worst.Add(near.Of(phi));
      EXPECT_EQ(near.centre(), c) << "recentred inside the radius at phi = " << phi;
    }
    EXPECT_LE(worst.sin, kTolerance) << "centre " << c;
    EXPECT_LE(worst.cos, kTolerance) << "centre " << c;
  }
}

TEST(NearAnglesTest, AnAngleBeyondTheRadiusBecomesTheCentre) {
  NearAngles near;
  near.Of(0.1);
  const double beyond = 0.1 + 1.001 * NearAngles::kRadius;
  const Angle a = near.Of(beyond);
  EXPECT_EQ(near.centre(), beyond);
  EXPECT_EQ(a.sin, std::sin(beyond));
  EXPECT_EQ(a.cos, std::cos(beyond));
  near.Of(0.1 + 0.999 * NearAngles::kRadius);  // within the radius of the new centre
  EXPECT_EQ(near.centre(), beyond);
  const Angle nan = near.Of(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(std::isnan(nan.sin) && std::isnan(nan.cos));
  near.Of(0.2);  // a NaN centre is left at the next finite angle
  EXPECT_EQ(near.centre(), 0.2);
}

TEST(NearAnglesTest, TrajectoriesOfASimulationAgreeWithLibm) {
  // Angles as the stages of 1 ms steps see them: a slow landing roll, and a
  // fast oscillation that crosses the radius every few steps.
  struct Case {
    double amplitude, omega;
  };
  for (const Case k : {Case{0.2, 1.0}, Case{1.5, 40.0}}) {
    NearAngles near;
    Worst worst;
    int recentred = 0;
    double centre = std::numeric_limits<double>::quiet_NaN();
    for (int step = 0; step < 10000; ++step) {
      for (const double c : {0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0}) {  // dopri5's stage times
        const double t = 1e-3 * (step + c);
        worst.Add(near.Of(-0.0873 + k.amplitude * std::sin(k.omega * t)));
        if (!(near.centre() == centre)) ++recentred;
        centre = near.centre();
      }
    }
    EXPECT_LE(worst.sin, kTolerance) << "amplitude " << k.amplitude;
    EXPECT_LE(worst.cos, kTolerance) << "amplitude " << k.amplitude;
    EXPECT_GT(recentred, 1);
  }
}

}  // namespace
}  // namespace tra
