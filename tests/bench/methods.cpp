#include "bench/methods.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "bench/dopri5_integrator.hpp"
#include "metrics/metrics.hpp"
#include "support/hybrid_model.hpp"
#include "support/reference_solver.hpp"
#include "support/rk_tableau.hpp"

namespace tra::bench {

Scenario MakeScenario(int case_number, bool continuous, double t_end) {
  Scenario s;
  s.case_number = case_number;
  s.continuous = continuous;
  Params& p = s.params;  // defaults: docs/model.md 5, Case 1, AISMC
  if (case_number == 2) p.reference.type = ReferenceType::kCosine;
  p.sim.t_end = t_end;
  if (continuous) {
    p.controller.sample_time = 0.0;
    p.sensor.noise_std_deg = 0.0;
  }
  p.Validate();
  s.id = "case" + std::to_string(case_number) + (continuous ? "_continuous" : "_sampled");
  s.title = "Case " + std::to_string(case_number) +
            (continuous ? ", continuous controller (no noise, rows every 1 ms)"
                        : ", sampled controller (1 kHz, ZOH, noise of seed 1)");
  if (!continuous) s.noise = GenerateNoise(p);
  return s;
}

const char* FamilyId(Family f) {
  switch (f) {
    case Family::kCvodeAdamsExact: return "cvode_adams_exact";
    case Family::kCvodeAdamsRestart: return "cvode_adams_restart";
    case Family::kCvodeBdfExact: return "cvode_bdf_exact";
    case Family::kSimDopri5: return "tra_dopri5";
    case Family::kRk4: return "rk4";
    case Family::kDop853Fixed: return "dop853_fixed";
    case Family::kDopri5: return "odeint_dopri5";
  }
  return "?";
}

const char* FamilyLegend(Family f) {
  switch (f) {
    case Family::kCvodeAdamsExact: return "CVODE Adams, hold=exact (default)";
    case Family::kCvodeAdamsRestart: return "CVODE Adams, hold=restart";
    case Family::kCvodeBdfExact: return "CVODE BDF, hold=exact";
    case Family::kSimDopri5: return "tra dopri5 (sim.method=dopri5)";
    case Family::kRk4: return "RK4, m steps per interval";
    case Family::kDop853Fixed: return "DOP853 fixed step, m per interval";
    case Family::kDopri5: return "odeint dopri5, dense output";
  }
  return "?";
}

bool IsCvode(Family f) {
  return f == Family::kCvodeAdamsExact || f == Family::kCvodeAdamsRestart || f == Family::kCvodeBdfExact;
}

bool IsSimulator(Family f) { return IsCvode(f) || f == Family::kSimDopri5; }

bool HasTolerance(Family f) { return IsSimulator(f) || f == Family::kDopri5; }

const std::vector<Family>& AllFamilies() {
  static const std::vector<Family> all = {Family::kCvodeAdamsExact, Family::kCvodeAdamsRestart,
                                          Family::kCvodeBdfExact,   Family::kSimDopri5,
                                          Family::kRk4,             Family::kDop853Fixed,
                                          Family::kDopri5};
  return all;
}

std::string DefaultToleranceText() {
  char buf[64];
  std::snprintf(buf, sizeof buf, "rtol %.0e, atol %.0e", DefaultRtol(), DefaultAtol());
  return buf;
}

std::string MethodSpec::SettingText() const {
  char buf[32];
  if (HasTolerance(family)) {
    std::snprintf(buf, sizeof buf, "%.0e", setting);
  } else {
    std::snprintf(buf, sizeof buf, "m=%d", static_cast<int>(setting));
  }
  return buf;
}

Runner::Runner(const Scenario& scenario) : scenario_(scenario) {}
Runner::~Runner() = default;

namespace {

template <class Integrator>
RunOutput RunModel(const Scenario& sc, Integrator& integrator, bool keep_phi) {
  RunOutput out;
  const Params& p = sc.params;
  testing::hybrid::Model model(p);
  // The same per-row work as the simulator's metrics-only run: the row and
  // the metrics.
  MetricsAccumulator metrics(p, DegToRad(p.sim.phi0_deg));
  if (keep_phi) out.phi.reserve(static_cast<size_t>(model.GridIntervals()) + 1);
  try {
    model.Run(integrator, sc.noise, [&](const TrajectoryRow& row) {
      metrics.Add(row);
      if (keep_phi) out.phi.push_back(row.phi);
    });
    out.ok = true;
  } catch (const std::exception& e) {
    out.message = e.what();
  }
  if (p.continuous()) metrics.SetIntegrals(model.effort, model.saturated_time, p.sim.t_end);
  out.rmse_rad = metrics.Finish().rmse_rad;
  out.steps = model.work.steps;
  out.rhs_evals = model.work.rhs_evals;
  out.root_evals = model.work.event_evals;
  out.restarts = model.work.restarts;
  out.events = static_cast<long>(model.events.size());
  return out;
}

}  // namespace

RunOutput Runner::Run(const MethodSpec& method, bool keep_phi) {
  const Scenario& sc = scenario_;
  switch (method.family) {
    case Family::kCvodeAdamsExact:
    case Family::kCvodeAdamsRestart:
    case Family::kCvodeBdfExact:
    case Family::kSimDopri5: {
      Params p = sc.params;
      p.sim.rtol = method.setting;
      p.sim.atol = method.setting * kAtolRatio;
      p.sim.method = method.family == Family::kCvodeBdfExact ? Method::kBdf
                     : method.family == Family::kSimDopri5  ? Method::kDopri5
                                                            : Method::kAdams;
      p.sim.hold = method.family == Family::kCvodeAdamsRestart ? HoldMethod::kRestart : HoldMethod::kExact;
      RunOutput out;
      RowObserver observer;
      if (keep_phi) {
        out.phi.reserve(static_cast<size_t>(p.GridIntervals()) + 1);
        observer = [&out](const TrajectoryRow& row) { out.phi.push_back(row.phi); };
      }
      const SimResult r = simulator_.Run(p, observer, sc.continuous ? nullptr : &sc.noise);
      out.ok = r.ok();
      out.message = r.message;
      out.steps = r.stats.steps;
      out.rhs_evals = r.stats.rhs_evals;
      out.root_evals = r.stats.root_evals;
      out.restarts = r.stats.reinits;
      out.events = static_cast<long>(r.events.size());
      out.rmse_rad = r.metrics.rmse_rad;
      return out;
    }
    case Family::kRk4: {
      const testing::hybrid::FixedStepRk<testing::Rk4Tableau> integrator(static_cast<int>(method.setting));
      return RunModel(sc, integrator, keep_phi);
    }
    case Family::kDop853Fixed: {
      const testing::hybrid::FixedStepRk<testing::Dop853Tableau> integrator(static_cast<int>(method.setting));
      return RunModel(sc, integrator, keep_phi);
    }
    case Family::kDopri5: {
      Dopri5Dense integrator(method.setting, method.setting * kAtolRatio, sc.params.GridStep());
      return RunModel(sc, integrator, keep_phi);
    }
  }
  throw std::logic_error("unknown method family");
}

std::vector<double> ReferencePhi(const Scenario& scenario, int substeps, long* events) {
  testing::ReferenceOptions opt;
  opt.substeps = substeps;
  const testing::ReferenceSolution ref = testing::ReferenceSimulate(scenario.params, scenario.noise, opt);
  std::vector<double> phi;
  phi.reserve(ref.rows.size());
  for (const TrajectoryRow& row : ref.rows) phi.push_back(row.phi);
  if (events) *events = static_cast<long>(ref.events.size());
  return phi;
}

double MaxAbsDifference(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double d = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    const double e = std::fabs(a[k] - b[k]);
    if (std::isnan(e)) return e;
    if (e > d) d = e;
  }
  return d;
}

}  // namespace tra::bench
