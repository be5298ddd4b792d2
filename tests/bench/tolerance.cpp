#include "bench/tolerance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "bench/measure.hpp"
#include "bench/methods.hpp"

namespace tra::bench {

namespace {

using testing::AccuracyScenario;

// The suite's scenarios without the keys the sweep sets (sim.method,
// sim.rtol, sim.atol), each distinct option list once: "dopri5_case1_aismc"
// is "case1_aismc" with another method, and both integrators run every one.
std::vector<AccuracyScenario> SweptScenarios(bool quick) {
  std::vector<AccuracyScenario> out;
  std::set<testing::OptionList> seen;
  for (const auto* list : {&testing::SampledAccuracyScenarios(), &testing::ContinuousAccuracyScenarios()}) {
    for (const AccuracyScenario& s : *list) {
      AccuracyScenario base{(s.continuous() ? "continuous/" : "sampled/") + s.name, {}};
      // (RequiredMargin reads controller.switching, which is kept.)
      for (const auto& kv : s.options)
        if (kv.first != "sim.method" && kv.first != "sim.rtol" && kv.first != "sim.atol") base.options.push_back(kv);
      if (!seen.insert(base.options).second) continue;
      out.push_back(std::move(base));
    }
  }
  if (quick) out.resize(3);
  return out;
}

const char* MethodText(Method m) {
  switch (m) {
    case Method::kAdams: return "CVODE Adams";
    case Method::kBdf: return "CVODE BDF";
    case Method::kDopri5: return "tra dopri5";
  }
  return "?";
}

// Median CPU time of `runs` metrics-only runs (the noise replayed).
double CpuPerRun(Simulator& sim, const Params& p, const std::vector<NoiseSample>& noise, int runs) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const double c0 = ThreadCpuSeconds();
    sim.Run(p, {}, p.continuous() ? nullptr : &noise);
    t.push_back(ThreadCpuSeconds() - c0);
  }
  return Summarize(t).median;
}

void Worst(double value, const std::string& where, double& worst, std::string& worst_where) {
  if (value > worst) {
    worst = value;
    worst_where = where;
  }
}

std::string Sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2e", x);
  return buf;
}

std::string Tol(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0e", x);
  return buf;
}

}  // namespace

ToleranceSweep RunToleranceSweep(bool quick, bool verbose) {
  const double t0 = WallSeconds();
  ToleranceSweep sweep;
  sweep.rtols = quick ? std::vector<double>{1e-6, 1e-10} : std::vector<double>{1e-6, 1e-7, 1e-8, 1e-9, 1e-10};
  sweep.methods = {Method::kAdams, Method::kDopri5};
  Simulator sim;
  for (const AccuracyScenario& s : SweptScenarios(quick)) {
    sweep.scenarios.push_back(s.name);
    const Params base = testing::ScenarioParams(s.options);
    const std::vector<NoiseSample> noise = testing::ScenarioNoise(base);
    const double r0 = WallSeconds();
    testing::ReferenceOptions ro;
    ro.substeps = testing::kReferenceSubsteps;
    const testing::ReferenceSolution ref = testing::ReferenceSimulate(base, noise, ro);
    sweep.reference_seconds += WallSeconds() - r0;
    for (Method m : sweep.methods)
      for (double rtol : sweep.rtols) {
        TolerancePoint pt;
        pt.scenario = s.name;
        pt.method = m;
        pt.rtol = rtol;
        pt.atol = rtol * kAtolRatio;
        pt.required_margin = s.RequiredMargin();
        Params p = base;
        p.sim.method = m;
        p.sim.rtol = pt.rtol;
        p.sim.atol = pt.atol;
        pt.accuracy = testing::MeasureAccuracy(sim, p, noise, ref);
        pt.cpu_seconds = CpuPerRun(sim, p, noise, quick ? 1 : 3);
        sweep.points.push_back(std::move(pt));
      }
    if (verbose) std::fprintf(stderr, "default tolerance: %s swept\n", s.name.c_str());
  }
  sweep.seconds = WallSeconds() - t0;
  return sweep;
}

std::vector<ToleranceSummary> ToleranceSweep::Summaries() const {
  std::vector<ToleranceSummary> out;
  for (Method m : methods)
    for (double rtol : rtols) {
      ToleranceSummary s;
      s.method = m;
      s.rtol = rtol;
      s.atol = rtol * kAtolRatio;
      for (const TolerancePoint& p : points) {
        if (p.method != m || p.rtol != rtol) continue;
        const testing::AccuracyResult& a = p.accuracy;
        s.cpu_seconds += p.cpu_seconds;
        if (p.scenario == "sampled/case1_aismc") s.case1_cpu_seconds = p.cpu_seconds;
        if (!a.ok) {
          ++s.failures;
          s.margin = s.sign_margin = 0;
          s.margin_where = s.sign_margin_where = p.scenario + ": " + a.failure;
          continue;
        }
        Worst(a.phi, p.scenario, s.phi, s.phi_where);
        Worst(a.l_m, p.scenario, s.l_m, s.l_m_where);
        Worst(a.event, p.scenario, s.event, s.event_where);
        const bool sign = p.required_margin < testing::kDefaultMargin;
        double& margin = sign ? s.sign_margin : s.margin;
        std::string& where = sign ? s.sign_margin_where : s.margin_where;
        if (s.failures == 0 && a.Margin() < margin) {
          margin = a.Margin();
          where = p.scenario;
        }
      }
      out.push_back(s);
    }
  return out;
}

double ToleranceSweep::LoosestFor(Method method) const {
  double best = NAN;
  for (const ToleranceSummary& s : Summaries())
    if (s.method == method && s.Meets() && !(s.rtol <= best)) best = s.rtol;
  return best;
}

double ToleranceSweep::ChosenRtol() const {
  double best = NAN;
  for (double rtol : rtols) {
    bool all = true;
    for (const ToleranceSummary& s : Summaries())
      if (s.rtol == rtol) all = all && s.Meets();
    if (all && !(rtol <= best)) best = rtol;
  }
  return best;
}

std::string ToleranceCsv(const ToleranceSweep& sweep) {
  std::ostringstream os;
  os << "scenario,method,rtol,atol,ok,phi_error_rad,l_m_error_m,event_error_s,margin,events,steps,cpu_ms,failure\n";
  os.precision(6);
  for (const TolerancePoint& p : sweep.points) {
    const testing::AccuracyResult& a = p.accuracy;
    os << p.scenario << ',' << MethodName(p.method) << ',' << p.rtol << ',' << p.atol << ',' << (a.ok ? 1 : 0) << ','
       << a.phi << ',' << a.l_m << ',' << a.event << ',' << a.Margin() << ',' << a.events << ',' << a.steps << ','
       << p.cpu_seconds * 1e3 << ',' << a.failure << '\n';
  }
  return os.str();
}

std::string ToleranceSection(const ToleranceSweep& sweep) {
  std::ostringstream md;
  md << "## Default tolerances\n\n";
  md << "Every scenario of the accuracy suite (`tests/support/accuracy.cpp`, the scenarios of "
        "`tests/sim/accuracy_test.cpp`: " << sweep.scenarios.size()
     << " distinct ones once `sim.method` and the tolerances are left out, sampled and continuous), run by the "
        "simulator with CVODE Adams and with `sim.method=dopri5` at rtol "
     << Tol(sweep.rtols.front()) << " ... " << Tol(sweep.rtols.back())
     << ", atol = rtol x 1e-2 (the ratio of the previous defaults: the states are of order 0.1 - 1 rad, m, rad/s, "
        "so atol only matters near zero crossings), against the reference (DOP853, "
     << testing::kReferenceSubsteps
     << " steps per grid interval, exact event location). The errors are the largest over every scenario: "
        "|phi - phi_ref| and |l_m - l_m_ref| over the grid rows, |t - t_ref| over the mass events; the margin is the "
        "smallest contract / error (contract 1e-6 rad, 1e-6 m, 1e-6 s); a run whose mass modes or events differ "
        "from the reference's counts as a failure. CPU: the sum over the scenarios of the median CPU time of a "
        "metrics-only run, and sampled Case 1 (AISMC) alone. Data: "
        "[data/default_tolerance.csv](data/default_tolerance.csv) (every scenario).\n\n";
  md << "| integrator | rtol | atol | max phi error [rad] (scenario) | max l_m error [m] | max event error [s] | "
        "margin, required 10 (scenario) | margin of sign switching, required 1 (scenario) | failures | "
        "CPU, all scenarios | CPU, sampled Case 1 |\n";
  md << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  auto margin = [](double m, double required, const std::string& where) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3g", m);
    const std::string bold = m >= required ? "" : "**";
    return bold + buf + bold + " (" + where + ")";
  };
  for (const ToleranceSummary& s : sweep.Summaries()) {
    char cpu[64], case1[64];
    std::snprintf(cpu, sizeof cpu, "%.1f ms", s.cpu_seconds * 1e3);
    std::snprintf(case1, sizeof case1, "%.2f ms", s.case1_cpu_seconds * 1e3);
    md << "| " << MethodText(s.method) << " | " << Tol(s.rtol) << " | " << Tol(s.atol) << " | " << Sci(s.phi) << " ("
       << s.phi_where << ") | " << Sci(s.l_m) << " (" << s.l_m_where << ") | " << Sci(s.event) << " ("
       << s.event_where << ") | " << margin(s.margin, testing::kDefaultMargin, s.margin_where) << " | "
       << margin(s.sign_margin, 1.0, s.sign_margin_where) << " | " << s.failures << " | " << cpu << " | " << case1
       << " |\n";
  }
  const double chosen = sweep.ChosenRtol();
  const Params defaults;
  md << "\n**Rule**: the default rtol is the loosest setting at which, with both integrators, every run has the "
        "reference's mass modes and events and every scenario keeps a margin of at least "
     << testing::kDefaultMargin
     << ", the sampled sign-switching law (`controller.switching=sign`) at least 1: its command jumps by 2 C / l at "
        "almost every sample, and a sample whose s is within the integration error of zero flips one switching "
        "decision, so its error does not fall in proportion to the tolerance. ";
  if (std::isnan(chosen)) {
    md << "No swept setting meets it.";
  } else {
    md << "Measured: **rtol " << Tol(chosen) << ", atol " << Tol(chosen * kAtolRatio) << "**";
    for (Method m : sweep.methods) {
      const double own = sweep.LoosestFor(m);
      md << "; " << MethodText(m) << " alone: " << (std::isnan(own) ? std::string("none") : Tol(own));
    }
    md << ". The model's default (`sim.rtol`, `sim.atol` in `src/model/params.hpp`) is rtol " << Tol(defaults.sim.rtol)
       << ", atol " << Tol(defaults.sim.atol)
       << (defaults.sim.rtol == chosen && defaults.sim.atol == chosen * kAtolRatio ? ": the measured one."
                                                                                  : ": **not the measured one**.");
  }
  md << " `tests/sim/accuracy_test.cpp` asserts the margin at the defaults on every scenario. The sweep took "
     << static_cast<long>(sweep.seconds + 0.5) << " s (references " << static_cast<long>(sweep.reference_seconds + 0.5)
     << " s).\n\n";
  return md.str();
}

}  // namespace tra::bench
