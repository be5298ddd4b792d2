// Analytic checks of the simulator: exact solutions where they exist.
#include "sim/simulator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <unsupported/Eigen/MatrixFunctions>

#include "model/options.hpp"
#include "model/plant.hpp"
#include "support/time_guard.hpp"

namespace tra {
namespace {

std::vector<TrajectoryRow> Rows(const Params& p, SimResult* result = nullptr) {
  std::vector<TrajectoryRow> rows;
  SimResult r = Simulate(p, [&rows](const TrajectoryRow& row) { rows.push_back(row); });
  EXPECT_TRUE(r.ok()) << r.message;
  if (result) *result = r;
  return rows;
}

// A plant without disturbance (m = 0) and the mass held by friction: the
// sampled closed loop is then linear, phi'' = l u_k on [t_k, t_k+1).
Params LinearCase(ControllerType type) {
  Params p;
  p.controller.type = type;
  p.mass.m = 0.0;
  p.mass.mu_k = p.mass.mu_s = 0.9;
  p.sensor.noise_std_deg = 0.0;
  p.sim.t_end = 3.0;
  p.actuator.u_max = 1e6;
  p.sim.rtol = 1e-12;
  p.sim.atol = 1e-14;
  return p;
}

// Tests against exact solutions run at rtol 1e-12: CVODE restarts at every
// sample, so its local errors (<= rtol |y| ~ 1e-13 on states of order 0.1..1)
// add up over at most ~3000 samples to ~1e-10 rad; 1e-9 leaves a margin of 10.
constexpr double kExactTol = 1e-9;

// Exact zero-order-hold discretisation of x' = A x + B u with A = [0 1; 0 0],
// B = [0; l], by the matrix exponential of the augmented [A B; 0 0] Ts.
void Discretise(double l, double ts, Eigen::Matrix2d& ad, Eigen::Vector2d& bd) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  m(0, 1) = 1.0;
  m(1, 2) = l;
  const Eigen::Matrix3d e = (m * ts).exp();
  ad = e.topLeftCorner<2, 2>();
  bd = e.topRightCorner<2, 1>();
}

TEST(SimulatorLinear, SampledPidMatchesExactDiscreteSolution) {
  const Params p = LinearCase(ControllerType::kPid);
  const std::vector<TrajectoryRow> rows = Rows(p);
  Eigen::Matrix2d ad;
  Eigen::Vector2d bd;
  const double ts = p.controller.sample_time;
  Discretise(p.plant.l, ts, ad, bd);
  Eigen::Vector2d x(DegToRad(p.sim.phi0_deg), p.sim.phi_dot0);
  const double phi_d = DegToRad(p.reference.value_deg);
  double integral = 0, e_prev = 0;
  ASSERT_EQ(rows.size(), 3001u);
  for (size_t k = 0; k < rows.size(); ++k) {
    const double e = x(0) - phi_d;
    if (k > 0) integral += ts * e_prev;
    const double u = -(p.controller.kP * e + p.controller.kI * integral + p.controller.kD * x(1));
    ASSERT_NEAR(rows[k].phi, x(0), kExactTol) << "k = " << k;
    ASSERT_NEAR(rows[k].phi_dot, x(1), kExactTol) << "k = " << k;
    // u amplifies the state error by at most kP + kD = 390.
    ASSERT_NEAR(rows[k].u, u, 400 * kExactTol) << "k = " << k;
    x = ad * x + bd * u;
    e_prev = e;
  }
}

TEST(SimulatorLinear, SampledAismcInsideBoundaryLayerMatchesExactDiscreteSolution) {
  Params p = LinearCase(ControllerType::kAismc);
  p.reference.type = ReferenceType::kCosine;  // phi_d'' is fed forward
  p.controller.Gamma = 50.0;                  // |s| < Gamma throughout: sat is linear
  const std::vector<TrajectoryRow> rows = Rows(p);
  Eigen::Matrix2d ad;
  Eigen::Vector2d bd;
  const double ts = p.controller.sample_time;
  Discretise(p.plant.l, ts, ad, bd);
  const ControllerParams& c = p.controller;
  Eigen::Vector2d x(DegToRad(p.sim.phi0_deg), p.sim.phi_dot0);
  double integral = 0, e_prev = 0, s_prev = 0, f_hat = c.f_hat_init, offset = 0;
  for (size_t k = 0; k < rows.size(); ++k) {
    const ReferenceValue ref = EvaluateReference(p.reference, k * ts);
    const double e = x(0) - ref.phi_d, ed = x(1) - ref.phi_d_dot;
    if (k == 0) offset = ed + c.k1 * e;
    if (k > 0) {
      integral += ts * e_prev;
      f_hat += c.gamma * ts * s_prev;
    }
    const double s = c.k1 * e + ed + c.k2 * integral - offset;
    ASSERT_LT(std::fabs(s), c.Gamma);
    const double u = (-c.k2 * e - f_hat + ref.phi_d_ddot - c.k1 * ed - c.C * s / c.Gamma) / p.plant.l;
    ASSERT_NEAR(rows[k].phi, x(0), kExactTol) << "k = " << k;
    // s = k1 e + ed + k2 I: at most (k1 + 1 + k2 t_end) times the state error.
    ASSERT_NEAR(rows[k].s, s, 200 * kExactTol) << "k = " << k;
    ASSERT_NEAR(rows[k].f_hat, f_hat, 200 * kExactTol) << "k = " << k;
    x = ad * x + bd * u;
    e_prev = e;
    s_prev = s;
  }
  EXPECT_EQ(rows[0].s, 0.0);  // s_0 = 0 exactly by construction of the surface
}

// phi held exactly: no control (zero gains) and no disturbance (m = 0).
Params FixedTilt(double phi_deg, double l_init, double v_init, Friction friction) {
  Params p;
  p.controller.type = ControllerType::kPid;
  p.controller.kP = p.controller.kI = p.controller.kD = 0.0;
  p.mass.m = 0.0;
  p.mass.l_init = l_init;
  p.mass.v_init = v_init;
  p.mass.friction = friction;
  p.sensor.noise_std_deg = 0.0;
  p.sim.phi0_deg = phi_deg;
  p.sim.t_end = 2.0;
  p.sim.rtol = 1e-12;
  p.sim.atol = 1e-14;
  return p;
}

TEST(SimulatorMass, ReleasedMassFollowsParabolaAndHitsStopAtExactTime) {
  for (Friction friction : {Friction::kCoulomb, Friction::kPaper}) {
    const Params p = FixedTilt(10.0, -0.1, 0.0, friction);
    SimResult r;
    const std::vector<TrajectoryRow> rows = Rows(p, &r);
    const double phi = DegToRad(10.0);
    const double a = p.plant.g * (std::sin(phi) - p.mass.mu_k * std::cos(phi));
    const double t_stop = std::sqrt(2.0 * (p.mass.l_max - p.mass.l_init) / a);
    ASSERT_EQ(r.events.size(), 1u);
    EXPECT_EQ(r.events[0].kind, EventKind::kStopPlus);
    EXPECT_NEAR(r.events[0].t, t_stop, kExactTol);
    for (const auto& row : rows) {
      const double expected = row.t < t_stop ? p.mass.l_init + 0.5 * a * row.t * row.t : p.mass.l_max;
      ASSERT_NEAR(row.l_m, expected, kExactTol) << "t = " << row.t;
      ASSERT_NEAR(row.l_m_dot, row.t < t_stop ? a * row.t : 0.0, kExactTol) << "t = " << row.t;
      ASSERT_EQ(row.phi, phi);
      // Paper friction reports the sign of v_m, which is 0 at release.
      const bool moving = row.t < t_stop && (friction == Friction::kCoulomb || row.t > 0);
      ASSERT_EQ(row.mass_mode, moving ? 1 : 0) << "t = " << row.t;
    }
  }
}

TEST(SimulatorMass, ThrownMassReversesAtExactTime) {
  // Thrown toward -l on a +10 deg tilt: decelerates with g (sin + mu_k cos),
  // stops at t1 = -v0 / a1, then slips back toward +l with g (sin - mu_k cos).
  const Params p = FixedTilt(10.0, 0.0, -0.5, Friction::kCoulomb);
  SimResult r;
  const std::vector<TrajectoryRow> rows = Rows(p, &r);
  const double phi = DegToRad(10.0), g = p.plant.g, mu = p.mass.mu_k;
  const double a1 = g * (std::sin(phi) + mu * std::cos(phi));
  const double a2 = g * (std::sin(phi) - mu * std::cos(phi));
  const double t1 = 0.5 / a1;
  const double l1 = -0.5 * t1 + 0.5 * a1 * t1 * t1;
  ASSERT_GE(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].kind, EventKind::kReverse);
  EXPECT_NEAR(r.events[0].t, t1, kExactTol);
  for (const auto& row : rows) {
    if (r.events.size() > 1 && row.t >= r.events[1].t) break;
    const double dt = row.t - t1;
    const double expected = row.t < t1 ? -0.5 * row.t + 0.5 * a1 * row.t * row.t : l1 + 0.5 * a2 * dt * dt;
    ASSERT_NEAR(row.l_m, expected, kExactTol) << "t = " << row.t;
  }
}

TEST(SimulatorMass, SlidingMassSticksWhereStictionHolds) {
  // 3 deg: |sin| < mu_s cos, so a mass thrown toward +l decelerates and sticks.
  const Params p = FixedTilt(3.0, 0.0, 0.2, Friction::kCoulomb);
  SimResult r;
  const std::vector<TrajectoryRow> rows = Rows(p, &r);
  const double phi = DegToRad(3.0);
  const double a = p.plant.g * (std::sin(phi) - p.mass.mu_k * std::cos(phi));
  ASSERT_LT(a, 0.0);
  const double t_stick = -0.2 / a;
  const double l_stick = 0.2 * t_stick + 0.5 * a * t_stick * t_stick;
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].kind, EventKind::kStick);
  EXPECT_NEAR(r.events[0].t, t_stick, kExactTol);
  EXPECT_NEAR(rows.back().l_m, l_stick, kExactTol);
  EXPECT_EQ(rows.back().l_m_dot, 0.0);
  EXPECT_EQ(rows.back().mass_mode, 0);
}

// Continuous AISMC with gradient adaptation and a constant disturbance
// (f_r = 0: the mass held at l_m = 0) but a wrong initial estimate: the
// paper's Lyapunov function V = s^2/2 + (f_r - f_hat)^2/2 has
// V' = -C s sat(s) <= 0, so V may never increase.
TEST(SimulatorContinuous, LyapunovFunctionNeverIncreases) {
  Params p;
  p.controller.sample_time = 0.0;
  p.sensor.noise_std_deg = 0.0;
  p.mass.l_init = 0.0;
  p.mass.mu_k = p.mass.mu_s = 0.5;
  p.controller.f_hat_init = 3.0;
  p.actuator.u_max = 1e6;
  p.sim.t_end = 5.0;
  p.sim.output_dt = 0.001;
  p.sim.rtol = 1e-12;
  p.sim.atol = 1e-14;
  const std::vector<TrajectoryRow> rows = Rows(p);
  const ControllerParams& c = p.controller;
  // V' = -C s sat(s), evaluated on a row.
  auto rate = [&c](const TrajectoryRow& r) {
    return c.C * r.s * (std::fabs(r.s) < c.Gamma ? r.s / c.Gamma : (r.s > 0 ? 1.0 : -1.0));
  };
  double v_prev = INFINITY, v0 = 0, dissipated = 0;
  for (size_t j = 0; j < rows.size(); ++j) {
    const TrajectoryRow& row = rows[j];
    ASSERT_EQ(row.f_r, 0.0);
    const double tilde = row.f_r - row.f_hat;
    const double v = 0.5 * row.s * row.s + 0.5 * tilde * tilde;
    // Slack: the integration error of V (rtol 1e-12 on values of order 1).
    ASSERT_LE(v, v_prev + 1e-10) << "t = " << row.t;
    if (j == 0) v0 = v;
    if (j > 0) dissipated += 0.5 * (rate(rows[j - 1]) + rate(row)) * (row.t - rows[j - 1].t);  // trapezoid
    v_prev = v;
  }
  EXPECT_DOUBLE_EQ(v0, 4.5);  // s_0 = 0 and f_hat_0 = 3
  EXPECT_LT(v_prev, v0);
  // V(T) - V(0) = -integral of C s sat(s) dt; the trapezoid rule on a 1 ms
  // grid of this smooth rate is accurate to far better than 1e-4 relative.
  EXPECT_NEAR(v0 - v_prev, dissipated, 1e-4 * dissipated);
}

// Zero-order hold: the sampled loop differs from the continuous one by O(Ts).
TEST(SimulatorContinuous, SampledRunConvergesToContinuousAtFirstOrder) {
  Params cont;
  cont.controller.sample_time = 0.0;
  cont.sensor.noise_std_deg = 0.0;
  cont.sim.t_end = 2.0;
  cont.sim.output_dt = 0.01;
  cont.sim.rtol = 1e-11;
  cont.sim.atol = 1e-13;
  const std::vector<TrajectoryRow> reference = Rows(cont);
  std::vector<double> errors;
  for (double ts : {1e-3, 5e-4, 2.5e-4, 1.25e-4}) {
    Params p = cont;
    p.controller.sample_time = ts;
    p.sim.output_dt = SimParams{}.output_dt;  // a sampled run has one row per sample
    const std::vector<TrajectoryRow> rows = Rows(p);
    const long stride = std::lround(0.01 / ts);
    double err = 0;
    for (size_t j = 0; j < reference.size(); ++j) err = std::fmax(err, std::fabs(rows[j * stride].phi - reference[j].phi));
    errors.push_back(err);
  }
  for (size_t i = 1; i < errors.size(); ++i) {
    const double order = std::log2(errors[i - 1] / errors[i]);
    EXPECT_NEAR(order, 1.0, 0.15) << "Ts ratio step " << i << ": errors " << errors[i - 1] << " -> " << errors[i];
  }
}

TEST(SimulatorContinuous, ClampKinksAreLocatedAndSaturatedTimeIsExact) {
  // A large initial error saturates the actuator at the start; the exit from
  // saturation is located as a root, so the saturated fraction is a time, not
  // a count of grid points: it must not depend on the output grid.
  Params p;
  p.controller.sample_time = 0.0;
  p.sensor.noise_std_deg = 0.0;
  p.sim.phi0_deg = -40.0;
  p.sim.t_end = 2.0;
  p.sim.output_dt = 0.01;
  const SimResult coarse = Simulate(p);
  p.sim.output_dt = 0.0005;
  const SimResult fine = Simulate(p);
  ASSERT_TRUE(coarse.ok() && fine.ok());
  EXPECT_GT(coarse.metrics.saturated_fraction, 0.01);
  EXPECT_NEAR(coarse.metrics.saturated_fraction, fine.metrics.saturated_fraction, 1e-7);
  EXPECT_NEAR(coarse.metrics.effort, fine.metrics.effort, 1e-6 * fine.metrics.effort);
}

TEST(SimulatorMethods, AdamsAndBdfAgree) {
  Params p;
  p.sim.t_end = 4.0;
  const std::vector<TrajectoryRow> adams = Rows(p);
  p.sim.method = Method::kBdf;
  const std::vector<TrajectoryRow> bdf = Rows(p);
  ASSERT_EQ(adams.size(), bdf.size());
  // Each is within ~1e-10 of the reference at the default tolerances (see
  // accuracy_test); two independent methods must agree to far below 1e-6.
  for (size_t k = 0; k < adams.size(); ++k) {
    ASSERT_NEAR(adams[k].phi, bdf[k].phi, 1e-8);
    ASSERT_NEAR(adams[k].l_m, bdf[k].l_m, 1e-8);
  }
}

TEST(SimulatorReentrancy, ReusedAndConcurrentSimulatorsGiveIdenticalResults) {
  Params a;
  a.sim.t_end = 2.0;
  Params b = a;
  b.controller.type = ControllerType::kPid;
  b.sensor.seed = 7;
  Params c = a;
  c.controller.sample_time = 0.0;
  c.sensor.noise_std_deg = 0.0;
  const SimResult ra = Simulate(a), rb = Simulate(b), rc = Simulate(c);
  Simulator reused;
  for (int round = 0; round < 2; ++round) {
    EXPECT_EQ(reused.Run(b).metrics.rmse_rad, rb.metrics.rmse_rad);
    EXPECT_EQ(reused.Run(c).metrics.rmse_rad, rc.metrics.rmse_rad);
    EXPECT_EQ(reused.Run(a).metrics.rmse_rad, ra.metrics.rmse_rad);
  }
  double ta = 0, tb = 0;
  std::thread t1([&] { ta = Simulate(a).metrics.rmse_rad; });
  std::thread t2([&] { tb = Simulate(b).metrics.rmse_rad; });
  t1.join();
  t2.join();
  EXPECT_EQ(ta, ra.metrics.rmse_rad);
  EXPECT_EQ(tb, rb.metrics.rmse_rad);
}

TEST(SimulatorStats, RestartHoldRestartsAtEverySampleAndEvent) {
  Params p;
  p.sim.hold = HoldMethod::kRestart;
  SimResult r = Simulate(p);
  ASSERT_TRUE(r.ok());
  // The first start is no restart; then one per sample interval after the
  // first, and one per event.
  EXPECT_EQ(r.stats.reinits, p.GridIntervals() - 1 + static_cast<long>(r.events.size()));
  EXPECT_GT(r.stats.steps, 0);
  EXPECT_GE(r.stats.rhs_evals, r.stats.steps);
  EXPECT_GT(r.stats.root_evals, 0);
  EXPECT_EQ(r.rows, p.GridIntervals() + 1);
}

TEST(SimulatorStats, ExactHoldKeepsTheHistoryAcrossSamples) {
  Params p;
  SimResult r = Simulate(p);
  ASSERT_TRUE(r.ok());
  // Restarts only at events and the rare re-anchoring of the held part.
  EXPECT_LT(r.stats.reinits, 20);
  EXPECT_GE(r.stats.reinits, static_cast<long>(r.events.size()));
  EXPECT_GE(r.stats.steps, p.GridIntervals());  // at least one step per sample: each is a stop time
}

TEST(SimulatorHold, ExactHoldAndRestartAgree) {
  // Two integrations of the same ZOH model: one keeps CVODE's history with the
  // held command's part of phi integrated exactly, one restarts every sample.
  for (ControllerType type : {ControllerType::kPid, ControllerType::kAismc}) {
    Params p;
    p.controller.type = type;
    p.reference.type = ReferenceType::kCosine;
    p.sim.rtol = 1e-12;
    p.sim.atol = 1e-14;
    SimResult a, b;
    const std::vector<TrajectoryRow> exact = Rows(p, &a);
    p.sim.hold = HoldMethod::kRestart;
    const std::vector<TrajectoryRow> restart = Rows(p, &b);
    ASSERT_EQ(a.events.size(), b.events.size());
    for (size_t i = 0; i < a.events.size(); ++i) EXPECT_NEAR(a.events[i].t, b.events[i].t, 1e-9);
    for (size_t k = 0; k < exact.size(); ++k) {
      ASSERT_NEAR(exact[k].phi, restart[k].phi, 1e-9) << "t = " << exact[k].t;
      ASSERT_NEAR(exact[k].l_m, restart[k].l_m, 1e-9) << "t = " << exact[k].t;
    }
  }
}

TEST(Simulator, ReadsNoFileTheCallerPassesTheNoiseOfANoiseFile) {
  Params p;
  p.sim.t_end = 0.01;  // 11 samples
  p.sensor.noise_file = "/nonexistent/noise.csv";
  // A noise file named and no noise passed: a programming error of the
  // caller, not an input error (std::invalid_argument is one too).
  try {
    Simulate(p);
    FAIL() << "ran without its noise";
  } catch (const std::invalid_argument& e) {
    FAIL() << "an input error: " << e.what();
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/noise.csv"), std::string::npos) << e.what();
  }
  // With the samples passed, the file is never opened, and the run is the
  // run of those samples with or without the file's name.
  std::vector<NoiseSample> noise(11);
  for (size_t k = 0; k < noise.size(); ++k) noise[k] = {1e-3 * static_cast<double>(k % 3), 0.0};
  const SimResult named = Simulate(p, {}, &noise);
  ASSERT_TRUE(named.ok()) << named.message;
  p.sensor.noise_file.clear();
  const SimResult unnamed = Simulate(p, {}, &noise);
  EXPECT_EQ(named.metrics.rmse_rad, unnamed.metrics.rmse_rad);
  EXPECT_EQ(named.metrics.tv_u, unnamed.metrics.tv_u);
  EXPECT_NE(Simulate(p).metrics.tv_u, unnamed.metrics.tv_u);  // the samples were used
  // Too few samples is an input error.
  noise.pop_back();
  EXPECT_THROW(Simulate(p, {}, &noise), std::invalid_argument);
}

TEST(SimulatorBudget, AContinuousRunStopsAtItsStepBudget) {
  // A thin (but allowed) boundary layer: about 2e4 steps; a budget of 1000 stops it early.
  Params p;
  for (const auto& [k, v] : std::vector<std::pair<std::string, std::string>>{{"controller.sample_time", "0"},
                                                                          {"sensor.noise_std_deg", "0"},
                                                                          {"controller.Gamma", "0.01"},
                                                                          {"sim.max_steps", "1000"}})
    SetOption(p, k, v);
  const SimResult r = tra::testing::WithinSeconds(60, "a continuous run with sim.max_steps", [&] { return Simulate(p); });
  EXPECT_EQ(r.status, Status::kSolverFailure);
  EXPECT_NE(r.message.find("took sim.max_steps = 1000 steps and reached t = "), std::string::npos) << r.message;
  EXPECT_LT(r.t_fail, p.sim.t_end);
  EXPECT_LE(r.stats.steps, 1001);
  // The default budget is far above what the run needs.
  SetOption(p, "sim.max_steps", std::to_string(SimParams{}.max_steps));
  EXPECT_EQ(Simulate(p).status, Status::kOk);
}

}  // namespace
}  // namespace tra
