// Self-checks of the reference solver against exact solutions: the mass on
// a tilt that is constant or turns at a constant rate (closed-form
// parabolas and their integrals), the sampled PID on the pure double
// integrator (exact discretisation by the matrix exponential), a clamped
// continuous P controller (parabola then harmonic oscillation), and the
// convergence order of the scheme.
#include "support/reference_solver.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <vector>

namespace tra::testing {
namespace {

// Event times are located to the resolution of t (about 2e-15 at t = 1);
// the closed forms below are evaluated to a few ulps. 1e-12 leaves a wide
// margin over both while still catching any step-size effect (a step is 5e-5).
constexpr double kEventTol = 1e-12;
// Rows: the scheme integrates the polynomial motions exactly and the
// trigonometric ones with a local error ~ (h w)^9 ~ 1e-40; what is left is
// the roundoff of ~1e4 steps and of the closed forms (about 1e-14).
constexpr double kRowTol = 1e-12;

/// The controller produces u = 0 and the mass does not act on the body
/// (m = 0, so f_r = 0): phi(t) = phi0 + phi_dot0 t exactly, and the mass
/// moves on a known tilt.
Params Kinematic(double phi0_deg, double phi_dot0, double t_end) {
  Params p;
  p.controller.type = ControllerType::kPid;
  p.controller.kP = p.controller.kI = p.controller.kD = 0.0;
  p.mass.m = 0.0;
  p.sim.phi0_deg = phi0_deg;
  p.sim.phi_dot0 = phi_dot0;
  p.sim.t_end = t_end;
  p.sensor.noise_std_deg = 0.0;
  return p;
}

/// Runs `p` with the sampled controller (Ts = 1e-3) and with the continuous
/// one (output_dt = 1e-3), calling `check` on both solutions.
void ForBothControllers(Params p, const std::function<void(const ReferenceSolution&)>& check) {
  for (const bool continuous : {false, true}) {
    SCOPED_TRACE(continuous ? "continuous controller" : "sampled controller");
    p.controller.sample_time = continuous ? 0.0 : 1e-3;
    p.sim.output_dt = 1e-3;
    check(ReferenceSimulate(p, {}));
  }
}

struct MassState {
  double l, v;
  int mode;
};

void ExpectEvents(const ReferenceSolution& sol, const std::vector<MassEvent>& expected) {
  ASSERT_EQ(sol.events.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(static_cast<int>(sol.events[i].kind), static_cast<int>(expected[i].kind)) << i;
    EXPECT_NEAR(sol.events[i].t, expected[i].t, kEventTol) << i;
  }
}

void ExpectRows(const ReferenceSolution& sol, double phi0, double phi_dot0,
                const std::function<MassState(double)>& exact) {
  for (const TrajectoryRow& row : sol.rows) {
    const MassState m = exact(row.t);
    ASSERT_NEAR(row.phi, phi0 + phi_dot0 * row.t, kRowTol) << row.t;
    ASSERT_NEAR(row.l_m, m.l, kRowTol) << row.t;
    ASSERT_NEAR(row.l_m_dot, m.v, kRowTol) << row.t;
    ASSERT_EQ(row.mass_mode, m.mode) << row.t;
    ASSERT_EQ(row.u, 0.0);
    ASSERT_EQ(row.f_r, 0.0);
  }
}

// ---------------------------------------------------------------------------
// Mass on a fixed tilt: piecewise parabolas.

TEST(ReferenceSolverMass, ReleasedFromRestFollowsParabolaToStop) {
  const Params p = Kinematic(20.0, 0.0, 1.0);
  const double phi = DegToRad(20.0), g = p.plant.g, mu = p.mass.mu_k;
  const double a = g * (std::sin(phi) - mu * std::cos(phi));  // > 0: slips toward +l
  const double l0 = p.mass.l_init, lmax = p.mass.l_max;
  const double t_stop = std::sqrt(2 * (lmax - l0) / a);
  ASSERT_LT(t_stop, p.sim.t_end);
  ForBothControllers(p, [&](const ReferenceSolution& sol) {
    ASSERT_EQ(sol.rows.size(), 1001u);
    ExpectEvents(sol, {{t_stop, EventKind::kStopPlus}});
    ExpectRows(sol, phi, 0.0, [&](double t) {
      if (t < t_stop) return MassState{l0 + 0.5 * a * t * t, a * t, 1};
      return MassState{lmax, 0.0, 0};  // stuck at the stop: -sin - mu_s cos < 0
    });
    EXPECT_EQ(sol.effort, 0.0);
    EXPECT_EQ(sol.saturated_time, 0.0);
  });
}

TEST(ReferenceSolverMass, PaperFrictionSlidesToMinusStopAndStays) {
  Params p = Kinematic(-20.0, 0.0, 1.0);
  p.mass.friction = Friction::kPaper;
  const double phi = DegToRad(-20.0), g = p.plant.g, mu = p.mass.mu_k;
  const double a = g * std::sin(phi) - mu * g * std::cos(phi);  // eq. 27, < 0
  const double l0 = p.mass.l_init, lmax = p.mass.l_max;
  const double t_stop = std::sqrt(2 * (l0 + lmax) / -a);
  ForBothControllers(p, [&](const ReferenceSolution& sol) {
    ExpectEvents(sol, {{t_stop, EventKind::kStopMinus}});
    ExpectRows(sol, phi, 0.0, [&](double t) {
      // paper: mass_mode = sign(v_m), 0 at a stop (and at t = 0, v = 0)
      if (t < t_stop) return MassState{l0 + 0.5 * a * t * t, a * t, t > 0 ? -1 : 0};
      return MassState{-lmax, 0.0, 0};  // a_m points outward: it stays
    });
  });
}

TEST(ReferenceSolverMass, ThrownUphillReversesThenHitsStop) {
  Params p = Kinematic(20.0, 0.0, 1.0);
  p.mass.l_init = 0.2;
  p.mass.v_init = -1.0;
  const double phi = DegToRad(20.0), g = p.plant.g, mu = p.mass.mu_k, lmax = p.mass.l_max;
  const double a_minus = g * (std::sin(phi) + mu * std::cos(phi));  // slipping toward -l
  const double a_plus = g * (std::sin(phi) - mu * std::cos(phi));   // then toward +l
  const double t1 = 1.0 / a_minus;                                  // v = -1 + a_minus t = 0
  const double l1 = 0.2 - 0.5 / a_minus;
  const double t2 = t1 + std::sqrt(2 * (lmax - l1) / a_plus);
  ForBothControllers(p, [&](const ReferenceSolution& sol) {
    ExpectEvents(sol, {{t1, EventKind::kReverse}, {t2, EventKind::kStopPlus}});
    ExpectRows(sol, phi, 0.0, [&](double t) {
      if (t < t1) return MassState{0.2 - t + 0.5 * a_minus * t * t, -1.0 + a_minus * t, -1};
      const double tau = t - t1;
      if (t < t2) return MassState{l1 + 0.5 * a_plus * tau * tau, a_plus * tau, 1};
      return MassState{lmax, 0.0, 0};
    });
  });
}

TEST(ReferenceSolverMass, SlowsDownAndSticksOnShallowTilt) {
  Params p = Kinematic(2.0, 0.0, 1.0);
  p.mass.l_init = 0.0;
  p.mass.v_init = 0.3;
  const double phi = DegToRad(2.0), g = p.plant.g, mu = p.mass.mu_k;
  ASSERT_LT(std::fabs(std::sin(phi)), p.mass.mu_s * std::cos(phi));
  const double a = g * (std::sin(phi) - mu * std::cos(phi));  // < 0
  const double t1 = -0.3 / a, l1 = -0.09 / (2 * a);
  ForBothControllers(p, [&](const ReferenceSolution& sol) {
    ExpectEvents(sol, {{t1, EventKind::kStick}});
    ExpectRows(sol, phi, 0.0, [&](double t) {
      if (t < t1) return MassState{0.3 * t + 0.5 * a * t * t, 0.3 + a * t, 1};
      return MassState{l1, 0.0, 0};
    });
  });
}

TEST(ReferenceSolverMass, HitsStopWhilePushedInwardAndLeavesAtOnce) {
  Params p = Kinematic(-20.0, 0.0, 1.5);
  p.mass.l_init = 0.3;
  p.mass.v_init = 3.0;
  const double phi = DegToRad(-20.0), g = p.plant.g, mu = p.mass.mu_k, lmax = p.mass.l_max;
  const double a_plus = g * (std::sin(phi) - mu * std::cos(phi));   // < 0
  const double a_minus = g * (std::sin(phi) + mu * std::cos(phi));  // < 0
  // 0.3 + 3 t + a_plus t^2 / 2 = lmax, smaller root in cancellation-free form.
  const double d = lmax - 0.3;
  const double t1 = 2 * d / (3.0 + std::sqrt(9.0 + 2 * a_plus * d));
  const double t2 = t1 + std::sqrt(2 * (2 * lmax) / -a_minus);
  ForBothControllers(p, [&](const ReferenceSolution& sol) {
    ExpectEvents(sol, {{t1, EventKind::kStopPlus},
                       {t1, EventKind::kBreakMinus},
                       {t2, EventKind::kStopMinus}});
    ExpectRows(sol, phi, 0.0, [&](double t) {
      if (t < t1) return MassState{0.3 + 3 * t + 0.5 * a_plus * t * t, 3 + a_plus * t, 1};
      const double tau = t - t1;
      if (t < t2) return MassState{lmax + 0.5 * a_minus * tau * tau, a_minus * tau, -1};
      return MassState{-lmax, 0.0, 0};
    });
  });
}

/// Newton's method on f with derivative df from t.
double Newton(const std::function<double(double)>& f, const std::function<double(double)>& df,
              double t) {
  for (int i = 0; i < 100; ++i) t -= f(t) / df(t);
  return t;
}

// Mass on a tilt turning at a constant rate w: phi = phi0 + w t. With
// theta = phi(t), theta_b = phi(t_b) and v(t_b) = 0, integrating
// a_m = g (sin theta - mu cos theta) once and twice over t = (theta - phi0)/w:
//   v = (g/w) [cos theta_b - cos theta - mu (sin theta - sin theta_b)]
//   l = l_b + (g/w^2) [cos theta_b (theta - theta_b) - (sin theta - sin theta_b)
//                      + mu (cos theta - cos theta_b) + mu sin theta_b (theta - theta_b)]
struct TurningSlide {
  double phi0, w, g, mu, t_b, l_b;
  double Theta(double t) const { return phi0 + w * t; }
  double V(double t) const {
    const double th = Theta(t), tb = Theta(t_b);
    return g / w * (std::cos(tb) - std::cos(th) - mu * (std::sin(th) - std::sin(tb)));
  }
  double L(double t) const {
    const double th = Theta(t), tb = Theta(t_b);
    return l_b + g / (w * w) *
                     (std::cos(tb) * (th - tb) - (std::sin(th) - std::sin(tb)) +
                      mu * (std::cos(th) - std::cos(tb)) + mu * std::sin(tb) * (th - tb));
  }
};

TEST(ReferenceSolverMass, BreaksAwayExactlyWhenTiltReachesFrictionAngle) {
  const double w = 0.5;
  const Params p = Kinematic(0.0, w, 1.5);
  const double mu = p.mass.mu_s;  // = mu_k
  ASSERT_EQ(p.mass.mu_k, p.mass.mu_s);
  // stuck at phi = 0; breaks toward +l when tan(phi) = mu_s
  const double t_b = std::atan(mu) / w;
  const TurningSlide slide{0.0, w, p.plant.g, mu, t_b, p.mass.l_init};
  const double t_stop = Newton([&](double t) { return slide.L(t) - p.mass.l_max; },
                               [&](double t) { return slide.V(t); }, t_b + 1.0);
  ASSERT_GT(t_stop, t_b);
  ASSERT_LT(t_stop, p.sim.t_end);
  ForBothControllers(p, [&](const ReferenceSolution& sol) {
    ExpectEvents(sol, {{t_b, EventKind::kBreakPlus}, {t_stop, EventKind::kStopPlus}});
    ExpectRows(sol, 0.0, w, [&](double t) {
      if (t < t_b) return MassState{p.mass.l_init, 0.0, 0};
      if (t < t_stop) return MassState{slide.L(t), slide.V(t), 1};
      return MassState{p.mass.l_max, 0.0, 0};
    });
  });
}

TEST(ReferenceSolverMass, PaperFrictionLeavesStopWhenAccelerationTurnsInward) {
  const double w = -0.5, phi0_deg = 10.0;
  Params p = Kinematic(phi0_deg, w, 1.5);
  p.mass.friction = Friction::kPaper;
  p.mass.l_init = p.mass.l_max;  // resting at +l_max, a_m > 0 pushes it outward
  const double phi0 = DegToRad(phi0_deg), mu = p.mass.mu_k;
  // a_m = g (sin phi - mu cos phi) turns negative (inward) at tan(phi) = mu_k
  const double t_leave = (std::atan(mu) - phi0) / w;
  const TurningSlide slide{phi0, w, p.plant.g, mu, t_leave, p.mass.l_max};
  const double t_stop = Newton([&](double t) { return slide.L(t) + p.mass.l_max; },
                               [&](double t) { return slide.V(t); }, t_leave + 1.0);
  ASSERT_GT(t_stop, t_leave);
  ASSERT_LT(t_stop, p.sim.t_end);
  ForBothControllers(p, [&](const ReferenceSolution& sol) {
    ExpectEvents(sol, {{t_leave, EventKind::kBreakMinus}, {t_stop, EventKind::kStopMinus}});
    ExpectRows(sol, phi0, w, [&](double t) {
      if (t < t_leave) return MassState{p.mass.l_max, 0.0, 0};
      if (t < t_stop) return MassState{slide.L(t), slide.V(t), -1};
      return MassState{-p.mass.l_max, 0.0, 0};  // a_m < 0 there: pushed outward, stays
    });
  });
}

// ---------------------------------------------------------------------------
// Convergence order.

double MaxStateDifference(const ReferenceSolution& a, const ReferenceSolution& b) {
  double d = 0;
  for (size_t k = 0; k < a.rows.size(); ++k) {
    d = std::max(d, std::fabs(a.rows[k].phi - b.rows[k].phi));
    d = std::max(d, std::fabs(a.rows[k].phi_dot - b.rows[k].phi_dot));
    d = std::max(d, std::fabs(a.rows[k].l_m - b.rows[k].l_m));
    d = std::max(d, std::fabs(a.rows[k].l_m_dot - b.rows[k].l_m_dot));
  }
  return d;
}

/// Errors of substeps s0, 2 s0, 4 s0 against 64 s0 (whose own error is
/// 2^-32 ... times smaller, far below the others) fall by 2^p per halving.
void ExpectOrder(const Params& p, int s0) {
  const ReferenceSolution fine = ReferenceSimulate(p, {}, {64 * s0});
  std::vector<double> err;
  for (const int s : {s0, 2 * s0, 4 * s0})
    err.push_back(MaxStateDifference(ReferenceSimulate(p, {}, {s}), fine));
  for (size_t i = 0; i + 1 < err.size(); ++i) {
    // well above roundoff (1e-15), else the ratio measures noise
    ASSERT_GT(err[i + 1], 1e-13) << "case too easy to measure the order";
    const double order = std::log2(err[i] / err[i + 1]);
    EXPECT_NEAR(order, kReferenceOrder, 0.75) << "errors " << err[i] << ", " << err[i + 1];
  }
}

TEST(ReferenceSolverConvergence, SmoothCaseConvergesAtOrderEight) {
  // Continuous PID, paper friction (no velocity events), stops out of reach,
  // no saturation: a smooth nonlinear ODE in all its states.
  Params p;
  p.controller.type = ControllerType::kPid;
  p.controller.kP = 20;
  p.controller.kI = 5;
  p.controller.kD = 8;
  p.controller.sample_time = 0.0;
  p.sim.output_dt = 0.5;
  p.sim.t_end = 2.0;
  p.mass.friction = Friction::kPaper;
  p.mass.l_init = 0.0;
  p.mass.l_max = 10.0;
  p.mass.m = 0.1;
  const ReferenceSolution sol = ReferenceSimulate(p, {});
  ASSERT_TRUE(sol.events.empty());
  ASSERT_EQ(sol.saturated_time, 0.0);
  ASSERT_GT(std::fabs(sol.rows.back().l_m), 1.0);  // the mass does move the body
  ExpectOrder(p, 1);
}

TEST(ReferenceSolverConvergence, LocatedKinksOfClampAndBoundaryLayerKeepTheOrder) {
  // Continuous AISMC that saturates at the start and leaves the boundary
  // layer: both kinks are crossed (twice each), and the order stays 8.
  Params p;
  p.controller.sample_time = 0.0;
  p.controller.Gamma = 0.2;
  p.sim.phi0_deg = -30.0;
  p.reference.type = ReferenceType::kCosine;
  p.sim.output_dt = 0.02;
  p.sim.t_end = 3.0;
  const ReferenceSolution sol = ReferenceSimulate(p, {});
  ASSERT_GT(sol.saturated_time, 0.05);
  const bool left_layer = std::any_of(sol.rows.begin(), sol.rows.end(), [&](const TrajectoryRow& r) {
    return std::fabs(r.s) > p.controller.Gamma;
  });
  ASSERT_TRUE(left_layer);
  ExpectOrder(p, 1);
}

// ---------------------------------------------------------------------------
// Event times do not depend on the step.

std::vector<NoiseSample> GaussianNoise(long n, double std_phi, double std_rate) {
  std::mt19937_64 engine(12345);
  std::normal_distribution<double> normal;
  std::vector<NoiseSample> noise(static_cast<size_t>(n));
  for (NoiseSample& s : noise) {
    s.n_phi = std_phi * normal(engine);
    s.n_rate = std_rate * normal(engine);
  }
  return noise;
}

void ExpectSameEvents(const Params& p, const std::vector<NoiseSample>& noise) {
  const ReferenceSolution coarse = ReferenceSimulate(p, noise, {10});
  const ReferenceSolution fine = ReferenceSimulate(p, noise, {40});
  ASSERT_GE(coarse.events.size(), 4u);
  ASSERT_EQ(coarse.events.size(), fine.events.size());
  for (size_t i = 0; i < fine.events.size(); ++i) {
    EXPECT_EQ(static_cast<int>(coarse.events[i].kind), static_cast<int>(fine.events[i].kind));
    EXPECT_NEAR(coarse.events[i].t, fine.events[i].t, 1e-10) << i;
  }
  EXPECT_NEAR(coarse.effort, fine.effort, 1e-9 * fine.effort);
  EXPECT_NEAR(coarse.saturated_time, fine.saturated_time, 1e-10);
}

TEST(ReferenceSolverEvents, Case2EventTimesIndependentOfStep) {
  Params p;  // Case 2: cosine reference; the mass sticks and breaks away repeatedly
  p.reference.type = ReferenceType::kCosine;
  for (const ControllerType type : {ControllerType::kAismc, ControllerType::kPid}) {
    SCOPED_TRACE(type == ControllerType::kPid ? "pid" : "aismc");
    p.controller.type = type;
    {
      SCOPED_TRACE("sampled, with noise");
      p.controller.sample_time = 1e-3;
      ExpectSameEvents(p, GaussianNoise(10001, DegToRad(0.115), 0.0));
    }
    {
      SCOPED_TRACE("continuous");
      p.controller.sample_time = 0.0;
      ExpectSameEvents(p, {});
    }
  }
}

// ---------------------------------------------------------------------------
// Sampled PID on phi'' = l u (m = 0): exactly linear between samples.

TEST(ReferenceSolverLinear, SampledPidMatchesMatrixExponential) {
  Params p;
  p.controller.type = ControllerType::kPid;
  p.reference.type = ReferenceType::kCosine;
  p.mass.m = 0.0;
  p.mass.mu_s = 0.9;  // and the mass stays stuck
  const double ts = p.controller.sample_time, l = p.plant.l, u_max = p.actuator.u_max;
  const long n = std::llround(p.sim.t_end / ts);
  const std::vector<NoiseSample> noise = GaussianNoise(n + 1, DegToRad(0.115), 0.01);
  const ReferenceSolution sol = ReferenceSimulate(p, noise);
  ASSERT_EQ(sol.rows.size(), static_cast<size_t>(n + 1));
  EXPECT_TRUE(sol.events.empty());

  // [Phi Gam; 0 1] = exp([A B; 0 0] Ts), A = [0 1; 0 0], B = [0; l]
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  m(0, 1) = 1.0;
  m(1, 2) = l;
  const Eigen::Matrix3d e = (m * ts).exp();
  const Eigen::Matrix2d phi_m = e.topLeftCorner<2, 2>();
  const Eigen::Vector2d gam = e.topRightCorner<2, 1>();

  const double a = DegToRad(p.reference.amplitude_deg), w = p.reference.omega;
  Eigen::Vector2d z(DegToRad(p.sim.phi0_deg), p.sim.phi_dot0);
  double integral = 0, e_prev = 0, effort = 0, saturated = 0;
  for (long k = 0; k <= n; ++k) {
    const double t = k * ts;
    const double e_k = z(0) + noise[k].n_phi - a * std::cos(w * t);
    const double ed_k = z(1) + noise[k].n_rate + a * w * std::sin(w * t);
    if (k > 0) integral += ts * e_prev;
    const double u_cmd = -(p.controller.kP * e_k + p.controller.kI * integral +
                           p.controller.kD * ed_k);
    const double u = std::clamp(u_cmd, -u_max, u_max);
    const TrajectoryRow& row = sol.rows[k];
    ASSERT_EQ(row.t, t);
    ASSERT_NEAR(row.phi, z(0), 1e-10) << t;
    ASSERT_NEAR(row.phi_dot, z(1), 1e-10) << t;
    ASSERT_NEAR(row.u_cmd, u_cmd, 1e-10 * std::max(1.0, std::fabs(u_cmd))) << t;
    ASSERT_NEAR(row.u, u, 1e-10 * std::max(1.0, std::fabs(u))) << t;
    ASSERT_EQ(row.phi_meas, row.phi + noise[k].n_phi);
    ASSERT_EQ(row.l_m, p.mass.l_init);
    ASSERT_EQ(row.mass_mode, 0);
    ASSERT_EQ(row.s, 0.0);
    ASSERT_EQ(row.f_hat, 0.0);
    if (k < n) {
      effort += u * u * ts;
      if (std::fabs(u_cmd) >= u_max) saturated += ts;
    }
    z = phi_m * z + gam * u;
    e_prev = e_k;
  }
  ASSERT_GT(saturated, 0.0);  // the clamp is exercised too
  EXPECT_NEAR(sol.effort, effort, 1e-10 * effort);
  EXPECT_NEAR(sol.saturated_time, saturated, 1e-12);
}

// ---------------------------------------------------------------------------
// Continuous P controller on phi'' = l u with the clamp: saturated parabola,
// then a harmonic oscillation after the located desaturation.

TEST(ReferenceSolverContinuous, ClampedProportionalControllerIsExact) {
  Params p;
  p.controller.type = ControllerType::kPid;
  p.controller.kI = p.controller.kD = 0.0;
  p.controller.sample_time = 0.0;
  p.reference.value_deg = 0.0;
  p.mass.m = 0.0;
  p.sim.output_dt = 0.01;
  p.sim.t_end = 0.18;
  const double kp = p.controller.kP, l = p.plant.l, u_max = p.actuator.u_max;
  const double e0 = DegToRad(p.sim.phi0_deg);  // reference 0
  ASSERT_GT(-kp * e0, u_max);                  // starts saturated
  // e = e0 + l u_max t^2 / 2 until -kp e = u_max:
  const double e1 = -u_max / kp;
  const double t1 = std::sqrt(2 * (e1 - e0) / (l * u_max));
  const double e1_dot = l * u_max * t1;
  // then e'' = -l kp e: e = e1 cos(w tau) + (e1_dot / w) sin(w tau)
  const double w = std::sqrt(l * kp), b = e1_dot / w;
  auto exact = [&](double t, double* phi, double* phi_dot) {
    if (t <= t1) {
      *phi = e0 + 0.5 * l * u_max * t * t;
      *phi_dot = l * u_max * t;
    } else {
      const double tau = t - t1;
      *phi = e1 * std::cos(w * tau) + b * std::sin(w * tau);
      *phi_dot = -e1 * w * std::sin(w * tau) + b * w * std::cos(w * tau);
    }
  };
  const ReferenceSolution sol = ReferenceSimulate(p, {});
  ASSERT_EQ(sol.rows.size(), 19u);
  for (const TrajectoryRow& row : sol.rows) {
    double phi, phi_dot;
    exact(row.t, &phi, &phi_dot);
    ASSERT_NEAR(row.phi, phi, kRowTol) << row.t;
    ASSERT_NEAR(row.phi_dot, phi_dot, kRowTol) << row.t;
    ASSERT_NEAR(row.u_cmd, -kp * phi, 1e3 * kRowTol) << row.t;
    ASSERT_EQ(row.phi_meas, row.phi);
    if (row.t > t1) {
      ASSERT_LT(std::fabs(row.u_cmd), u_max) << "does not saturate again";
    }
  }
  const double tau = p.sim.t_end - t1;
  // integral of (e1 cos + b sin)^2 over [0, tau]
  const double s2 = std::sin(2 * w * tau), c2 = std::cos(2 * w * tau);
  const double sq = e1 * e1 * (tau / 2 + s2 / (4 * w)) + b * b * (tau / 2 - s2 / (4 * w)) +
                    e1 * b * (1 - c2) / (2 * w);
  EXPECT_NEAR(sol.saturated_time, t1, kEventTol);
  EXPECT_NEAR(sol.effort, u_max * u_max * t1 + kp * kp * sq, 1e-11);
}

// ---------------------------------------------------------------------------
// The sampled AISMC follows docs/model.md 4 sample by sample.

TEST(ReferenceSolverController, SampledAismcFollowsTheDiscreteLaws) {
  for (const Switching sw : {Switching::kSat, Switching::kSign}) {
    for (const Adaptation ad : {Adaptation::kGradient, Adaptation::kAlgebraic, Adaptation::kNone}) {
      Params p;
      p.reference.type = ReferenceType::kCosine;
      p.controller.switching = sw;
      p.controller.adaptation = ad;
      p.controller.f_hat_init = 0.7;
      p.sim.t_end = 1.0;
      const auto& c = p.controller;
      const double ts = c.sample_time;
      const std::vector<NoiseSample> noise = GaussianNoise(1001, DegToRad(0.115), 0.002);
      const ReferenceSolution sol = ReferenceSimulate(p, noise);
      const double a = DegToRad(p.reference.amplitude_deg), w = p.reference.omega;
      double integral = 0, f_hat_grad = c.f_hat_init, e_prev = 0, s_prev = 0, e0 = 0, ed0 = 0;
      for (size_t k = 0; k < sol.rows.size(); ++k) {
        const TrajectoryRow& row = sol.rows[k];
        const double t = row.t;
        const double e = row.phi + noise[k].n_phi - a * std::cos(w * t);
        const double ed = row.phi_dot + noise[k].n_rate + a * w * std::sin(w * t);
        if (k == 0) {
          e0 = e;
          ed0 = ed;
        } else {
          integral += ts * e_prev;
          f_hat_grad += c.gamma * ts * s_prev;
        }
        const double s = c.k1 * e + ed + c.k2 * integral - ed0 - c.k1 * e0;
        const double f_hat = ad == Adaptation::kGradient ? f_hat_grad
                             : ad == Adaptation::kAlgebraic ? s
                                                            : 0.0;
        if (k == 0) {
          ASSERT_EQ(row.s, 0.0);  // exactly: sign(s_0) = 0
          ASSERT_EQ(row.f_hat, ad == Adaptation::kGradient ? c.f_hat_init : 0.0);
        }
        const double sws = sw == Switching::kSign ? (row.s > 0) - (row.s < 0)
                           : std::fabs(row.s) < c.Gamma ? row.s / c.Gamma
                                                        : (row.s > 0) - (row.s < 0);
        const double u_cmd = (-c.k2 * e - f_hat - a * w * w * std::cos(w * t) - c.k1 * ed -
                              c.C * sws) / p.plant.l;
        ASSERT_NEAR(row.s, s, 1e-13) << k;
        ASSERT_NEAR(row.f_hat, f_hat, 1e-13) << k;
        ASSERT_NEAR(row.u_cmd, u_cmd, 1e-11) << k;
        ASSERT_EQ(row.phi_ref, a * std::cos(w * t));
        e_prev = e;
        s_prev = s;
      }
    }
  }
}

TEST(ReferenceSolverInput, RefusesIllPosedSettings) {
  Params p;
  p.controller.sample_time = 0.0;
  p.controller.switching = Switching::kSign;
  EXPECT_THROW(ReferenceSimulate(p, {}), std::invalid_argument);
  Params q;
  q.mass.mu_k = 0.2;
  q.mass.mu_s = 0.1;
  EXPECT_THROW(ReferenceSimulate(q, {}), std::invalid_argument);
  Params r;
  EXPECT_THROW(ReferenceSimulate(r, {}, {0}), std::invalid_argument);
}

}  // namespace
}  // namespace tra::testing
