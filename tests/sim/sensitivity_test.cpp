// The exact derivatives of a run (Simulator::Differentiate) against central
// finite differences of the plain run, on runs that cross every kind of
// event, in both controller modes; the obstructions where no derivative
// exists.
//
// Tolerance. The derivative is that of the computed run; a central
// difference of the computed run with step h has a truncation error
// ~ h^2 |f'''| / 6 and a noise ~ (eps + rtol-level step jitter) |f| / h. With
// rtol = 1e-12 the two meet at a plateau for h ~ 1e-4..1e-3 (relative to the
// option's size), where the quotient is good to ~1e-8 of the derivative's
// scale. The step study below picks h in the plateau (where successive
// quotients agree best) and prints it; agreement is required to 1e-6 of the
// scale (or to three times the quotients' own change at the plateau, where
// that is larger: see ExpectAgreesWithCentralDifferences) (the largest |derivative| of the quantity over the run, so that the
// zero crossings of a derivative along the trajectory do not count as
// relative errors).
#include "sim/simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "model/params_of.hpp"
#include "sim/gradient_check.hpp"

namespace tra {
namespace {

constexpr double kAgreement = 1e-6;

struct Tangent {
  double t;
  std::vector<double> d;
};

struct DualRun {
  SimResult result;
  Sensitivity sens;
  std::vector<Tangent> rows;
  std::vector<double> u;  // the applied input of each row
  // Per option, the step below which tv_u = sum |u_k - u_k-1| is smooth: the
  // least |u_k - u_k-1| / |d(u_k - u_k-1)/dp| (a difference through zero is
  // a kink of |.|, so a central difference with a larger step is not a
  // derivative of tv_u, though the derivative at p exists).
  std::vector<double> tv_radius;
};

DualRun Differentiate(const Params& p, const std::vector<std::string>& options) {
  Simulator sim;
  DualRun run;
  run.result = sim.Differentiate(
      p, options, run.sens, [&run](const TrajectoryRow& r) { run.u.push_back(r.u); },
      [&run, &options](double t, const double* d, bool) {
        run.rows.push_back({t, std::vector<double>(d, d + options.size() * kTangentColumns)});
      });
  run.tv_radius.assign(options.size(), INFINITY);
  for (size_t j = 0; j < options.size(); ++j) {
    for (size_t k = 1; k < run.rows.size(); ++k) {
      const size_t c = j * kTangentColumns + 5;
      const double du = run.u[k] - run.u[k - 1], ddu = run.rows[k].d[c] - run.rows[k - 1].d[c];
      if (ddu != 0) run.tv_radius[j] = std::min(run.tv_radius[j], std::fabs(du / ddu));
    }
    // nor may a step move a transition across a grid row (u_k is not smooth in p there)
    for (const auto& e : run.sens.event_time) {
      double gap = INFINITY;
      for (const Tangent& r : run.rows) gap = std::min(gap, std::fabs(r.t - e.t));
      if (e.dt[j] != 0) run.tv_radius[j] = std::min(run.tv_radius[j], gap / std::fabs(e.dt[j]));
    }
  }
  return run;
}

double OptionValue(const Params& p, const std::string& option) {
  const auto& names = DifferentiableOptions();
  Params q = p;
  return *NumericField(q, static_cast<int>(std::find(names.begin(), names.end(), option) - names.begin()));
}

// Whether row time t is within the shift h |dt_e/dp| (with a margin) of a
// transition: a state that jumps there (v_m to 0 at a stop or a stick) has
// no derivative at fixed t for that step, and a central difference across
// the jump is not one.
bool NearEvent(const DualRun& exact, size_t j, double t, double h) {
  for (const auto& e : exact.sens.event_time)
    if (std::fabs(t - e.t) <= 4 * h * std::fabs(e.dt[j]) + 1e-9) return true;
  return false;
}

// The largest relative disagreement of the central difference at h with the
// exact derivatives of option j: over the metrics with a gradient, and over
// the trajectory columns phi, phi_dot, l_m, l_m_dot, u (each relative to its
// largest |derivative| over the run; rows NearEvent left out).
double Disagreement(const DualRun& exact, size_t j, const CentralDifferenceResult& fd, double h,
                    std::string* worst) {
  double e = 0;
  for (const auto& [metric, d] : exact.sens.gradient) {
    if (metric == "tv_u" && h >= exact.tv_radius[j]) continue;
    const double ad = d[j], q = fd.metrics.at(metric);
    const double r = std::fabs(q - ad) / std::max(std::fabs(ad), 1e-9);
    if (r > e) {
      e = r;
      *worst = metric;
    }
  }
  for (int c : {0, 1, 2, 3, 5}) {
    double scale = 0, diff = 0;
    for (size_t k = 0; k < exact.rows.size() && k < fd.rows.size(); ++k) {
      const double ad = exact.rows[k].d[j * kTangentColumns + static_cast<size_t>(c)];
      scale = std::max(scale, std::fabs(ad));
      if (NearEvent(exact, j, exact.rows[k].t, h)) continue;
      diff = std::max(diff, std::fabs(fd.rows[k][static_cast<size_t>(c)] - ad));
    }
    const double r = diff / std::max(scale, 1e-9);
    if (r > e) {
      e = r;
      *worst = kTangentColumnNames[c];
    }
  }
  return e;
}

// The step study for each option: central differences at h = s 10^-k/2,
// k = 4..14 (s the option's size); the plateau is where two successive
// quotients agree best, and there the quotient must agree with the exact
// derivatives. Returns the exact run.
DualRun ExpectAgreesWithCentralDifferences(const Params& p, const std::vector<std::string>& options,
                                           double agreement = kAgreement) {
  const DualRun exact = Differentiate(p, options);
  EXPECT_TRUE(exact.result.ok()) << exact.result.message;
  EXPECT_EQ(exact.sens.Status(), "ok");
  Simulator sim;
  for (size_t j = 0; j < options.size(); ++j) {
    const double size = std::max(std::fabs(OptionValue(p, options[j])), 1e-2);
    std::vector<CentralDifferenceResult> study;
    std::vector<double> steps;
    for (int k = 4; k <= 14; ++k) {
      steps.push_back(size * std::pow(10.0, -k / 2.0));
      study.push_back(CentralDifference(sim, p, options[j], steps.back(), true));
    }
    // the plateau: the least change between successive quotients (both ok)
    size_t best = 0;
    double best_change = INFINITY;
    std::printf("  d/d%s step study (h, disagreement with the exact derivative; tv_u smooth for h < %.3g):\n",
                options[j].c_str(), exact.tv_radius[j]);
    for (size_t i = 0; i < study.size(); ++i) {
      std::string worst = "-";
      const double e = study[i].ok() ? Disagreement(exact, j, study[i], steps[i], &worst) : NAN;
      std::printf("    h = %-10.3g %-10.3g (%s)%s\n", steps[i], e, worst.c_str(),
                  study[i].ok() ? "" : "  events differ");
      if (i == 0 || !study[i].ok() || !study[i - 1].ok()) continue;
      // the change from the quotient before: metrics and columns, as Disagreement measures
      DualRun previous = exact;
      for (size_t k = 0; k < previous.rows.size() && k < study[i - 1].rows.size(); ++k)
        for (int c = 0; c < kTangentColumns; ++c)
          previous.rows[k].d[j * kTangentColumns + static_cast<size_t>(c)] = study[i - 1].rows[k][static_cast<size_t>(c)];
      for (auto& [m, d] : previous.sens.gradient) d[j] = study[i - 1].metrics.at(m);
      std::string w;
      const double change = Disagreement(previous, j, study[i], steps[i - 1], &w);
      if (change < best_change) {
        best_change = change;
        best = i;
      }
    }
    EXPECT_TRUE(study[best].ok()) << study[best].status;
    std::string worst;
    const double e = Disagreement(exact, j, study[best], steps[best], &worst);
    // Where the quotient itself is less accurate than `agreement` (its change
    // at the plateau: the adaptive steps of continuous mode move with p by
    // ~rtol, a noise ~rtol/h over thousands of rows of tv_u), the bound is
    // three times that change; the quotient must be good to 1e-4 for a test.
    const double bound = std::max(agreement, 3 * best_change);
    std::printf("    plateau h = %.3g: quotients change by %.3g, disagreement %.3g (%s), bound %.3g\n", steps[best],
                best_change, e, worst.c_str(), bound);
    EXPECT_LE(best_change, 1e-4) << "d/d" << options[j] << ": no plateau of the central differences";
    EXPECT_LE(e, bound) << "d/d" << options[j] << " at the plateau h = " << steps[best] << ": " << worst;
  }
  return exact;
}

std::set<std::string> Kinds(const SimResult& r) {
  std::set<std::string> kinds;
  for (const MassEvent& e : r.events) kinds.insert(EventName(e.kind));
  return kinds;
}

// The integration tolerance of the comparisons (see the top of the file).
// CVODE's steps move with p (by ~rtol) where dopri5's error control keeps
// them: its central differences are noisier, so it integrates tighter still.
Params Tight(Params p, Method method = Method::kDopri5) {
  p.sim.method = method;
  const bool cvode = method != Method::kDopri5;
  p.sim.rtol = cvode ? 1e-13 : 1e-12;
  p.sim.atol = cvode ? 1e-15 : 1e-14;
  return p;
}

// Sampled AISMC, the mass held by friction all along: no event.
TEST(Sensitivity, SampledWithoutEvents) {
  Params p = Tight(Params{});
  p.mass.mu_k = p.mass.mu_s = 0.9;
  p.sim.t_end = 1.0;
  const DualRun run = ExpectAgreesWithCentralDifferences(
      p, {"mass.J_m", "controller.k1", "sim.phi0_deg", "mass.m", "controller.C", "controller.gamma"});
  EXPECT_TRUE(run.result.events.empty());
}

// The row values of a run with derivatives are the plain run's, bit for bit.
TEST(Sensitivity, RowsAreThePlainRuns) {
  Params p = Tight(Params{});
  p.sim.t_end = 1.0;
  std::vector<TrajectoryRow> plain, dual;
  Simulator sim;
  const SimResult a = sim.Run(p, [&](const TrajectoryRow& r) { plain.push_back(r); });
  Sensitivity sens;
  const SimResult b = sim.Differentiate(p, {"mass.mu_k"}, sens, [&](const TrajectoryRow& r) { dual.push_back(r); });
  ASSERT_EQ(plain.size(), dual.size());
  for (size_t k = 0; k < plain.size(); ++k) {
    EXPECT_EQ(plain[k].phi, dual[k].phi);
    EXPECT_EQ(plain[k].l_m, dual[k].l_m);
    EXPECT_EQ(plain[k].u, dual[k].u);
  }
  EXPECT_EQ(a.metrics.rmse_rad, b.metrics.rmse_rad);
  EXPECT_EQ(a.events.size(), b.events.size());
}

// A cosine reference that makes the mass stick, break away and hit a stop.
Params StickSlip(Method method = Method::kDopri5) {
  Params p = Tight(Params{}, method);
  p.reference.type = ReferenceType::kCosine;
  p.reference.amplitude_deg = 12;
  p.reference.omega = 2;
  p.mass.mu_k = 0.1;
  p.mass.mu_s = 0.15;
  p.sim.t_end = 4.0;
  return p;
}

TEST(Sensitivity, SampledStickBreakAwayAndStop) {
  const Params p = StickSlip();
  const DualRun run = ExpectAgreesWithCentralDifferences(
      p, {"mass.mu_k", "mass.mu_s", "mass.l_max", "controller.k1", "sim.phi0_deg", "mass.l_init", "mass.J_m",
          "reference.amplitude_deg"});
  const std::set<std::string> kinds = Kinds(run.result);
  for (const char* k : {"stick", "break-", "stop-", "break+"}) EXPECT_TRUE(kinds.count(k)) << k;
  // every transition has its time's derivative
  EXPECT_EQ(run.sens.event_time.size(), run.result.events.size());
}

TEST(Sensitivity, SampledReversal) {
  Params p = Tight(Params{});
  p.reference.type = ReferenceType::kCosine;
  p.reference.amplitude_deg = 15;
  p.reference.omega = 3;
  p.mass.mu_s = 0.1;
  p.sim.t_end = 3.5;
  const DualRun run =
      ExpectAgreesWithCentralDifferences(p, {"mass.mu_k", "reference.omega", "controller.k2", "plant.l"});
  EXPECT_TRUE(Kinds(run.result).count("reverse"));
}

// The sampled AISMC with a delay line, f_hat's adaptation, a lagged and clamped actuator.
Params ControllerMap(Method method = Method::kDopri5) {
  Params p = StickSlip(method);
  p.controller.delay_samples = 3;
  p.actuator.u_max = 12;
  p.actuator.tau = 0.02;
  p.controller.f_hat_init = 0.3;
  return p;
}

// The controller's discrete map: the delay line, the adaptation, the lagged
// actuator and the clamp (saturated samples: derivative 0 of the command,
// that of u_max of the input).
TEST(Sensitivity, SampledControllerMapAismc) {
  const Params p = ControllerMap();
  const DualRun run = ExpectAgreesWithCentralDifferences(
      p, {"actuator.u_max", "actuator.tau", "controller.gamma", "controller.f_hat_init", "controller.Gamma",
          "actuator.effectiveness", "mass.mu_k"});
  EXPECT_GT(run.result.metrics.saturated_fraction, 0.0);
}

TEST(Sensitivity, SampledControllerMapPid) {
  Params p = StickSlip();
  p.controller.type = ControllerType::kPid;
  p.controller.delay_samples = 2;
  p.actuator.u_max = 20;
  const DualRun run = ExpectAgreesWithCentralDifferences(
      p, {"controller.kP", "controller.kI", "controller.kD", "actuator.u_max", "mass.mu_s"});
  EXPECT_GT(run.result.metrics.saturated_fraction, 0.0);
  EXPECT_FALSE(run.result.events.empty());
}

// Continuous mode: the clamp's and the boundary layer's kinks.
Params ContinuousKinks(Method method = Method::kDopri5) {
  Params p = StickSlip(method);
  p.controller.sample_time = 0.0;
  p.sensor.noise_std_deg = 0.0;
  p.actuator.u_max = 12;
  p.controller.Gamma = 0.05;
  p.mass.l_max = 0.2;  // the loop stays controllable with the mass at a stop: m g l_max / J_m < l u_max
  return p;
}

TEST(Sensitivity, ContinuousClampAndSatKinks) {
  const Params p = ContinuousKinks();
  const DualRun run = ExpectAgreesWithCentralDifferences(
      p, {"actuator.u_max", "controller.Gamma", "controller.k1", "controller.C", "mass.mu_k", "mass.l_max",
          "sim.phi0_deg", "reference.omega"});
  std::set<std::string> kinks;
  for (const auto& e : run.sens.event_time) kinks.insert(e.kind);
  EXPECT_TRUE(kinks.count("clamp"));
  EXPECT_TRUE(kinks.count("sat"));
  EXPECT_TRUE(kinks.count("stick"));
  EXPECT_TRUE(kinks.count("stop-"));
  EXPECT_TRUE(kinks.count("stop+"));
}

TEST(Sensitivity, ContinuousPidWithLag) {
  Params p = ContinuousKinks();
  p.controller.type = ControllerType::kPid;
  p.actuator.u_max = 20;
  p.actuator.tau = 0.01;
  const DualRun run = ExpectAgreesWithCentralDifferences(
      p, {"controller.kP", "controller.kD", "actuator.tau", "actuator.u_max", "mass.mu_s"});
  std::set<std::string> kinks;
  for (const auto& e : run.sens.event_time) kinks.insert(e.kind);
  EXPECT_TRUE(kinks.count("clamp"));
}

// A step across which the event sequence changes is reported, not averaged:
// l_max just above the farthest the mass goes, so that l_max - h makes it hit
// the stop and l_max + h not.
TEST(Sensitivity, EventSequenceChangeWithinTheStepIsReported) {
  Params p = StickSlip();
  p.mass.l_max = 5.0;
  p.sim.t_end = 1.8;
  double reach = 0;
  Simulator sim;
  const SimResult far = sim.Run(p, [&reach](const TrajectoryRow& r) { reach = std::max(reach, std::fabs(r.l_m)); });
  ASSERT_TRUE(far.ok());
  for (const MassEvent& e : far.events) ASSERT_NE(std::string(EventName(e.kind)).substr(0, 4), "stop");
  p.mass.l_max = reach + 1e-6;
  const CentralDifferenceResult across = CentralDifference(sim, p, "mass.l_max", 1e-4);
  EXPECT_FALSE(across.ok());
  EXPECT_NE(across.status.find("event sequence changes"), std::string::npos) << across.status;
  // a step that stays on one side is a quotient
  EXPECT_TRUE(CentralDifference(sim, p, "mass.l_max", 1e-7).ok());
}

// Where the derivative does not exist the run says so and gives no number.
TEST(Sensitivity, ObstructionsAreReported) {
  // the initial mode chosen by the sign of v_init = 0
  Params p = StickSlip();
  p.sim.t_end = 0.5;
  DualRun run = Differentiate(p, {"mass.v_init"});
  EXPECT_EQ(run.sens.obstruction.kind, "initial_mode");
  EXPECT_TRUE(run.sens.gradient.empty());
  EXPECT_NE(run.sens.Status(), "ok");
  // the clamp exactly at its corner: u_max = |u_cmd| of the first sample
  double u0 = 0;
  Simulator sim;
  bool first = true;
  sim.Run(p, [&](const TrajectoryRow& r) {
    if (first) u0 = r.u_cmd;
    first = false;
  });
  p.actuator.u_max = std::fabs(u0);
  run = Differentiate(p, {"controller.k1"});
  EXPECT_EQ(run.sens.obstruction.kind, "clamp");
  EXPECT_EQ(run.sens.obstruction.t, 0.0);
  EXPECT_TRUE(run.sens.gradient.empty());
  // and a derivative that exists: no obstruction
  p.actuator.u_max = std::fabs(u0) * 1.01;
  run = Differentiate(p, {"controller.k1"});
  EXPECT_EQ(run.sens.Status(), "ok");
  EXPECT_FALSE(run.sens.gradient.empty());
}

TEST(Sensitivity, RefusesOptionsWithoutADerivative) {
  Params p;
  p.sim.method = Method::kDopri5;
  EXPECT_THROW(ParseSensitivityOptions("controller.sample_time", p), std::invalid_argument);
  EXPECT_THROW(ParseSensitivityOptions("mass.mu_k,mass.mu_k", p), std::invalid_argument);
  EXPECT_THROW(ParseSensitivityOptions("actuator.tau", p), std::invalid_argument);
  EXPECT_THROW(ParseSensitivityOptions("mass.mu_k,", p), std::invalid_argument);
  EXPECT_EQ(ParseSensitivityOptions(" mass.mu_k , sim.phi0_deg", p),
            (std::vector<std::string>{"mass.mu_k", "sim.phi0_deg"}));
  p.sim.method = Method::kAdams;  // CVODES's forward sensitivities
  EXPECT_EQ(ParseSensitivityOptions("mass.mu_k", p), (std::vector<std::string>{"mass.mu_k"}));
}

// ---- CVODE's methods: CVODES's forward sensitivities, with the same jumps
// at the transitions and the same sampled map, against central differences
// of the plain CVODE runs.

// The values of a run with sensitivities are the plain run's where CVODES
// says its state took the plain steps (Sensitivity::plain_values).
TEST(SensitivityCvode, RowsAreThePlainRuns) {
  for (Method m : {Method::kBdf, Method::kAdams}) {
    for (const Params& p : {StickSlip(m), ContinuousKinks(m)}) {
      std::vector<TrajectoryRow> plain, dual;
      Simulator sim;
      const SimResult a = sim.Run(p, [&](const TrajectoryRow& r) { plain.push_back(r); });
      Sensitivity sens;
      const SimResult b =
          sim.Differentiate(p, {"mass.mu_k", "controller.k1"}, sens, [&](const TrajectoryRow& r) { dual.push_back(r); });
      ASSERT_TRUE(a.ok() && b.ok()) << b.message;
      EXPECT_TRUE(sens.plain_values) << MethodName(m);
      ASSERT_EQ(plain.size(), dual.size());
      size_t differ = 0;
      for (size_t k = 0; k < plain.size(); ++k)
        differ += plain[k].phi != dual[k].phi || plain[k].l_m != dual[k].l_m || plain[k].u != dual[k].u;
      EXPECT_EQ(differ, 0u) << MethodName(m);
      EXPECT_EQ(a.metrics.rmse_rad, b.metrics.rmse_rad);
      EXPECT_EQ(a.stats.steps, b.stats.steps);
      EXPECT_EQ(a.events.size(), b.events.size());
    }
  }
}

TEST(SensitivityCvode, SampledStickBreakAwayAndStopBdf) {
  const Params p = StickSlip(Method::kBdf);
  const DualRun run =
      ExpectAgreesWithCentralDifferences(p, {"mass.mu_k", "mass.mu_s", "mass.l_max", "controller.k1", "sim.phi0_deg"});
  const std::set<std::string> kinds = Kinds(run.result);
  for (const char* k : {"stick", "break-", "stop-", "break+"}) EXPECT_TRUE(kinds.count(k)) << k;
  EXPECT_EQ(run.sens.event_time.size(), run.result.events.size());
}

TEST(SensitivityCvode, SampledReversalAdams) {
  Params p = Tight(Params{}, Method::kAdams);
  p.reference.type = ReferenceType::kCosine;
  p.reference.amplitude_deg = 15;
  p.reference.omega = 3;
  p.mass.mu_s = 0.1;
  p.sim.t_end = 3.5;
  const DualRun run = ExpectAgreesWithCentralDifferences(p, {"mass.mu_k", "reference.omega", "plant.l"});
  EXPECT_TRUE(Kinds(run.result).count("reverse"));
}

// The sampled map on CVODE's held-input pieces. (d/dcontroller.Gamma has no
// plateau of CVODE's central differences here, whose step sequence moves
// with Gamma: AgreesWithTheExplicitIntegration checks it.)
TEST(SensitivityCvode, SampledControllerMapsBdf) {
  Params p = ControllerMap(Method::kBdf);
  DualRun run =
      ExpectAgreesWithCentralDifferences(p, {"actuator.u_max", "actuator.tau", "controller.gamma", "mass.mu_k"});
  EXPECT_GT(run.result.metrics.saturated_fraction, 0.0);
  p.controller.type = ControllerType::kPid;
  p.actuator.u_max = 20;
  run = ExpectAgreesWithCentralDifferences(p, {"controller.kP", "controller.kI", "controller.kD", "mass.mu_s"});
  EXPECT_GT(run.result.metrics.saturated_fraction, 0.0);
}

TEST(SensitivityCvode, ContinuousClampAndSatKinksBdf) {
  const Params p = ContinuousKinks(Method::kBdf);
  const DualRun run = ExpectAgreesWithCentralDifferences(
      p, {"actuator.u_max", "controller.Gamma", "controller.k1", "mass.mu_k", "mass.l_max"});
  std::set<std::string> kinds;
  for (const auto& e : run.sens.event_time) kinds.insert(e.kind);
  for (const char* k : {"clamp", "sat", "stick", "stop-", "stop+"}) EXPECT_TRUE(kinds.count(k)) << k;
}

TEST(SensitivityCvode, ContinuousPidWithLagAdams) {
  Params p = ContinuousKinks(Method::kAdams);
  p.controller.type = ControllerType::kPid;
  p.actuator.u_max = 20;
  p.actuator.tau = 0.01;
  const DualRun run =
      ExpectAgreesWithCentralDifferences(p, {"controller.kP", "controller.kD", "actuator.tau", "mass.mu_s"});
  std::set<std::string> kinds;
  for (const auto& e : run.sens.event_time) kinds.insert(e.kind);
  EXPECT_TRUE(kinds.count("clamp"));
}

// Two integrators, one derivative: CVODES's sensitivities and dopri5's
// variational equations at tight tolerances approximate the same exact
// derivative, so their metrics' gradients agree to well within 1e-6.
TEST(SensitivityCvode, AgreesWithTheExplicitIntegration) {
  const std::vector<std::string> options = {"mass.mu_k", "controller.k1", "controller.gamma", "mass.l_max",
                                            "controller.Gamma", "actuator.u_max", "sim.phi0_deg"};
  for (int kind = 0; kind < 3; ++kind) {
    const char* names[] = {"stick-slip", "controller map", "continuous"};
    std::map<std::string, std::vector<double>> reference;
    for (Method m : {Method::kDopri5, Method::kBdf, Method::kAdams}) {
      const Params p = kind == 0 ? StickSlip(m) : (kind == 1 ? ControllerMap(m) : ContinuousKinks(m));
      Simulator sim;
      Sensitivity sens;
      ASSERT_TRUE(sim.Differentiate(p, options, sens).ok());
      ASSERT_EQ(sens.Status(), "ok");
      if (m == Method::kDopri5) {
        reference = sens.gradient;
        continue;
      }
      for (const auto& [metric, d] : reference) {
        if (metric == "tv_u") continue;  // a sum over the grid of |du|: its derivative is the least smooth (see Disagreement)
        ASSERT_TRUE(sens.gradient.count(metric)) << metric;
        for (size_t j = 0; j < options.size(); ++j)
          EXPECT_NEAR(sens.gradient.at(metric)[j], d[j], 1e-6 * std::max(1.0, std::fabs(d[j])))
              << MethodName(m) << " " << names[kind] << ": d" << metric << "/d" << options[j];
      }
    }
  }
}

// A step across which the event sequence changes is reported with CVODE too.
TEST(SensitivityCvode, EventSequenceChangeWithinTheStepIsReported) {
  Params p = StickSlip(Method::kBdf);
  p.mass.l_max = 5.0;
  p.sim.t_end = 1.8;
  double reach = 0;
  Simulator sim;
  ASSERT_TRUE(sim.Run(p, [&reach](const TrajectoryRow& r) { reach = std::max(reach, std::fabs(r.l_m)); }).ok());
  p.mass.l_max = reach + 1e-6;
  const CentralDifferenceResult across = CentralDifference(sim, p, "mass.l_max", 1e-4);
  EXPECT_NE(across.status.find("event sequence changes"), std::string::npos) << across.status;
  EXPECT_TRUE(CentralDifference(sim, p, "mass.l_max", 1e-7).ok());
}

}  // namespace
}  // namespace tra
