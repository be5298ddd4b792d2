// The mass's modes and transitions (docs/model.md section 1) and the reference.
#include "model/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tra {
namespace {

TEST(Reference, CosineAndItsExactDerivatives) {
  ReferenceParams r;
  r.type = ReferenceType::kCosine;
  r.amplitude_deg = 5.0;
  r.omega = 2.0;
  r.offset_deg = 1.0;
  const double t = 0.7, a = DegToRad(5.0);
  const ReferenceValue v = EvaluateReference(r, t);
  EXPECT_DOUBLE_EQ(v.phi_d, DegToRad(1.0) + a * std::cos(2.0 * t));
  EXPECT_DOUBLE_EQ(v.phi_d_dot, -2.0 * a * std::sin(2.0 * t));
  EXPECT_DOUBLE_EQ(v.phi_d_ddot, -4.0 * a * std::cos(2.0 * t));
  // The derivative agrees with a central difference (error O(h^2) ~ 1e-10).
  const double h = 1e-5;
  EXPECT_NEAR(v.phi_d_dot, (EvaluateReference(r, t + h).phi_d - EvaluateReference(r, t - h).phi_d) / (2 * h), 1e-8);
  r.type = ReferenceType::kConstant;
  r.value_deg = -5;
  EXPECT_EQ(EvaluateReference(r, 3.0).phi_d, DegToRad(-5.0));
  EXPECT_EQ(EvaluateReference(r, 3.0).phi_d_ddot, 0.0);
}

TEST(Disturbance, PaperEquation28) {
  Params p;
  EXPECT_DOUBLE_EQ(Disturbance(p, 0.3, -0.1), -0.1 * 3.0 * 9.81 * std::cos(0.3) / 1.25);
}

TEST(MassModes, CoulombAccelerations) {
  MassParams m;
  const double phi = 0.2, g = 9.81;
  EXPECT_DOUBLE_EQ(MassAcceleration(m, g, {MassMode::kSlipPlus, 0}, phi), g * (std::sin(phi) - 0.08 * std::cos(phi)));
  EXPECT_DOUBLE_EQ(MassAcceleration(m, g, {MassMode::kSlipMinus, 0}, phi), g * (std::sin(phi) + 0.08 * std::cos(phi)));
  EXPECT_EQ(MassAcceleration(m, g, {MassMode::kStuck, 0}, phi), 0.0);
  m.friction = Friction::kPaper;
  EXPECT_DOUBLE_EQ(MassAcceleration(m, g, {MassMode::kFree, 0}, -0.2), g * std::sin(-0.2) - 0.08 * g * std::cos(-0.2));
}

TEST(MassModes, InitialMode) {
  MassParams m;
  // -10 deg: |sin| = 0.174 > mu_s cos = 0.079: slips toward -l.
  EXPECT_EQ(InitialMassMode(m, DegToRad(-10)).motion, MassMode::kSlipMinus);
  // 2 deg: held by stiction.
  EXPECT_EQ(InitialMassMode(m, DegToRad(2)).motion, MassMode::kStuck);
  // a velocity decides, whatever the tilt
  m.v_init = 0.1;
  EXPECT_EQ(InitialMassMode(m, DegToRad(-10)).motion, MassMode::kSlipPlus);
  // at the -l_max stop, pushed outward: resting there
  m.v_init = 0;
  m.l_init = -0.5;
  const MassMode at_stop = InitialMassMode(m, DegToRad(-10));
  EXPECT_EQ(at_stop.motion, MassMode::kStuck);
  EXPECT_EQ(at_stop.stop, -1);
  m.friction = Friction::kPaper;
  EXPECT_EQ(InitialMassMode(m, DegToRad(-10)).stop, -1);
  m.l_init = 0.0;
  EXPECT_EQ(InitialMassMode(m, DegToRad(-10)).motion, MassMode::kFree);
}

TEST(MassModes, RootFunctionsActivePerMode) {
  MassParams m;
  double g[kMassRoots];
  const double phi = DegToRad(3.0);
  MassRoots(m, 9.81, {MassMode::kSlipPlus, 0}, phi, 0.2, 0.3, g);
  EXPECT_DOUBLE_EQ(g[0], 0.3);           // mode * v_m
  EXPECT_DOUBLE_EQ(g[1], 0.2 - 0.5);     // mode * l_m - l_max
  EXPECT_LT(g[2], 0);                    // break-away inactive while slipping
  EXPECT_LT(g[3], 0);
  MassRoots(m, 9.81, {MassMode::kStuck, +1}, phi, 0.5, 0.0, g);
  EXPECT_LT(g[2], 0);  // no break-away toward +l from the + stop (inactive constant)
  EXPECT_EQ(g[2], -1.0);
  EXPECT_DOUBLE_EQ(g[3], -std::sin(phi) - 0.08 * std::cos(phi));
  int d[kMassRoots];
  MassRootDirections(Friction::kCoulomb, d);
  EXPECT_EQ(d[0], -1);
  EXPECT_EQ(d[2], +1);
}

TEST(MassModes, Transitions) {
  MassParams m;
  MassMode mode{MassMode::kSlipPlus, 0};
  double l = 0.1, v = 1e-17;
  EventKind kinds[2];
  // Velocity zero at 2 deg: stiction holds, it sticks.
  ASSERT_EQ(ApplyMassRoot(m, 0, DegToRad(2), mode, l, v, kinds), 1);
  EXPECT_EQ(kinds[0], EventKind::kStick);
  EXPECT_EQ(mode.motion, MassMode::kStuck);
  EXPECT_EQ(v, 0.0);
  // Velocity zero at -10 deg while slipping toward +l: it reverses.
  mode = {MassMode::kSlipPlus, 0};
  ASSERT_EQ(ApplyMassRoot(m, 0, DegToRad(-10), mode, l, v, kinds), 1);
  EXPECT_EQ(kinds[0], EventKind::kReverse);
  EXPECT_EQ(mode.motion, MassMode::kSlipMinus);
  // End stop: inelastic, placed exactly at -l_max.
  l = -0.4999999;
  v = -0.3;
  ASSERT_EQ(ApplyMassRoot(m, 1, DegToRad(-10), mode, l, v, kinds), 1);
  EXPECT_EQ(kinds[0], EventKind::kStopMinus);
  EXPECT_EQ(l, -0.5);
  EXPECT_EQ(v, 0.0);
  EXPECT_EQ(mode.stop, -1);
  // Break-away toward +l.
  ASSERT_EQ(ApplyMassRoot(m, 2, DegToRad(10), mode, l, v, kinds), 1);
  EXPECT_EQ(kinds[0], EventKind::kBreakPlus);
  EXPECT_EQ(mode.motion, MassMode::kSlipPlus);
  EXPECT_EQ(mode.stop, 0);
  // Hitting the + stop while tilted hard toward -l: stop+ then break- at once.
  mode = {MassMode::kSlipPlus, 0};
  l = 0.4999;
  v = 0.01;
  ASSERT_EQ(ApplyMassRoot(m, 1, DegToRad(-20), mode, l, v, kinds), 2);
  EXPECT_EQ(kinds[0], EventKind::kStopPlus);
  EXPECT_EQ(kinds[1], EventKind::kBreakMinus);
  EXPECT_EQ(mode.motion, MassMode::kSlipMinus);
  EXPECT_EQ(l, 0.5);
  EXPECT_EQ(v, 0.0);
}

// An Angle holds exactly libm's sin and cos of phi, and the disturbance
// from it is the one from phi (the simulator computes them once per phi;
// MassAcceleration and MassRoots of phi are written on the Angle form).
TEST(Angle, SameBitsAsFromPhi) {
  const Params p;
  for (double phi : {-0.7, -0.1, 0.0, 0.05, 0.3, 1.2}) {
    const Angle a(phi);
    EXPECT_EQ(a.phi, phi);
    EXPECT_EQ(a.sin, std::sin(phi));
    EXPECT_EQ(a.cos, std::cos(phi));
    EXPECT_EQ(Disturbance(p, a, -0.2), Disturbance(p, phi, -0.2));
  }
}

}  // namespace
}  // namespace tra
