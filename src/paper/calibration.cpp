#include "paper/calibration.hpp"

#include <cmath>
#include <stdexcept>

#include "base/files.hpp"
#include "base/number.hpp"
#include "base/text.hpp"
#include "fit/evaluate.hpp"
#include "fit/output.hpp"
#include "model/options.hpp"
#include "paper/markdown.hpp"

namespace tra::paper {
namespace {

// The tolerance given to each target: 5 % of a Table I value (the model is
// not the paper's, so this is a tolerance, not the print's three digits),
// 10 percentage points for an overshoot the paper gives as "about".
constexpr double kRmseSigma = 0.05;
constexpr double kFeatureSigma = 10.0;
// The overshoots the paper's text describes: PID, Case 1 and Case 2 [%].
constexpr double kPaperOvershoot[2] = {60.0, 35.0};

struct ParameterSpec {
  std::string spec;  // "mass.mu_k+mass.mu_s"
  double lower, upper;
};

struct TargetSpec {
  int controller;
  std::string metric;
  double value, sigma;
};

struct FitSpec {
  std::string id, title, comment;
  int case_index;
  std::vector<ParameterSpec> parameters;
  std::vector<TargetSpec> targets;
  long starts, max_evals;
};

const std::vector<ParameterSpec> kMassParameters = {{"mass.J_m", 0.8, 5.0}, {"mass.mu_k+mass.mu_s", 0.0, 0.3}};
const std::vector<ParameterSpec> kCosineParameters = {
    {"reference.amplitude_deg", 1.0, 15.0}, {"reference.phase_deg", -180.0, 180.0}, {"reference.offset_deg", -10.0, 10.0}};

std::vector<TargetSpec> RmseTargets(int c, bool degrees) {
  std::vector<TargetSpec> t;
  for (int k = 0; k < kControllerCount; ++k)
    t.push_back({k, degrees ? "rmse_deg" : "rmse_rad", kPaperRmse[c][k], kRmseSigma * kPaperRmse[c][k]});
  return t;
}

std::vector<FitSpec> Specs() {
  std::vector<TargetSpec> case1 = RmseTargets(0, false), case2 = RmseTargets(1, false);
  case1.push_back({0, "overshoot_pct", kPaperOvershoot[0], kFeatureSigma});
  case2.push_back({0, "peak_error_pct", kPaperOvershoot[1], kFeatureSigma});
  return {
      {"case1_rad", "Case 1, Table I read as radians", "Case 1: J_m and mu_k = mu_s fitted to Table I's Case 1 "
       "(read as radians) and the PID overshoot of about 60 %; the sign of phi(0) enumerated.",
       0, kMassParameters, case1, 2, 60},
      {"case2_rad", "Case 2, Table I read as radians", "Case 2: the cosine's amplitude, phase and offset fitted to "
       "Table I's Case 2 (read as radians) and the PID overshoot of about 35 %, with J_m and mu from case1_rad; the "
       "sign of phi(0) enumerated.",
       1, kCosineParameters, case2, 3, 80},
      {"case2_deg", "Case 2, Table I read as degrees", "Case 2 with Table I read as degrees (as printed): the cosine "
       "fitted to the two RMSE values, J_m and mu from case1_rad; the sign of phi(0) enumerated.",
       1, kCosineParameters, RmseTargets(1, true), 2, 40},
  };
}

// The study file of a fit: the model (the case with the fitted mass of an
// earlier fit, integrated by dopri5) and its [fit] section.
std::string FitIni(const FitSpec& spec, const Params& model) {
  std::string ini = Commented("Written by tra reproduce (src/paper/calibration.cpp): " + spec.comment +
                              "\n`tra fit THIS_FILE --out DIR` repeats the fit.");
  ini += "\n" + ToIni(model) + "\n[fit]\n";
  std::vector<std::string> names;
  for (const ParameterSpec& p : spec.parameters) names.push_back(p.spec);
  ini += "params = " + Join(names) + "\n";
  for (const ParameterSpec& p : spec.parameters) {
    const std::string first = p.spec.substr(0, p.spec.find('+'));
    ini += "lower." + first + " = " + FormatDouble(p.lower) + "\nupper." + first + " = " + FormatDouble(p.upper) + "\n";
  }
  ini += "enumerate = sim.phi0_deg:-10|10\n";
  for (const TargetSpec& t : spec.targets) {
    const std::string key = std::string("study.") + ControllerName(ControllerOf(t.controller)) + "." + t.metric;
    ini += "target." + key + " = " + FormatDouble(t.value) + "\nsigma." + key + " = " + FormatDouble(t.sigma) + "\n";
  }
  return ini + "starts = " + std::to_string(spec.starts) + "\nmax_evals = " + std::to_string(spec.max_evals) + "\n";
}

CalibrationFit RunOneFit(const FitSpec& spec, const Params& model, const std::string& dir, int jobs) {
  CalibrationFit f;
  f.id = spec.id;
  f.title = spec.title;
  f.case_index = spec.case_index;
  f.ini = FitIni(spec, model);
  const std::string path = dir + "/" + spec.id + ".ini";
  WriteFileAtomically(path, f.ini);
  f.study = fit::LoadFitStudy(path);
  fit::FitOptions options = f.study.setup.options;
  options.threads = jobs;
  f.outcome = fit::RunFit(f.study.problem, options);
  options.starts *= 2;
  options.max_evals *= 2;
  f.twice = fit::RunFit(f.study.problem, options);
  return f;
}

}  // namespace

std::string FittedValue(const CalibrationFit& f, const std::string& name) {
  const fit::CombinationFit& best = f.outcome.Best();
  for (const auto& [option, value] : best.assignment)
    if (option == name) return value;
  const auto& parameters = f.study.problem.parameters;
  for (size_t j = 0; j < parameters.size(); ++j)
    for (const std::string& option : parameters[j].options)
      if (option == name) return FormatDouble(best.x()[j]);
  throw std::logic_error("FittedValue: " + name + " is not fitted by " + f.id);
}

double RunMetric(const Run& run, const std::string& metric) {
  // The scale of fit::PeakTracker: the cosine's amplitude, or the step of a constant reference.
  const Params& p = run.params;
  const double scale = p.reference.type == ReferenceType::kCosine ? std::fabs(p.reference.amplitude_deg)
                                                                  : std::fabs(p.reference.value_deg - p.sim.phi0_deg);
  const double peak = scale > 0 ? 100.0 * run.extra.max_abs_e_deg / scale : NAN;
  return fit::TargetMetric(run.result.metrics, peak, metric);
}

namespace {

Overrides MassOverrides(const CalibrationFit& case1) {
  return {{"mass.J_m", FittedValue(case1, "mass.J_m")},
          {"mass.mu_k", FittedValue(case1, "mass.mu_k")},
          {"mass.mu_s", FittedValue(case1, "mass.mu_s")}};
}

// The fitted set with the studies' own integrator: Case 1 from case1_rad, Case 2 from case2_rad.
std::vector<Run> Reproduce(const Cases& cases, const Calibration& c, int jobs) {
  const CalibrationFit& one = c.Fit("case1_rad");
  const CalibrationFit& two = c.Fit("case2_rad");
  Overrides o1 = MassOverrides(one), o2 = MassOverrides(one);
  o1.emplace_back("sim.phi0_deg", FittedValue(one, "sim.phi0_deg"));
  for (const char* name : {"sim.phi0_deg", "reference.amplitude_deg", "reference.phase_deg", "reference.offset_deg"})
    o2.emplace_back(name, FittedValue(two, name));
  std::vector<Run> runs;
  for (int case_index = 0; case_index < kCaseCount; ++case_index) {
    for (int k = 0; k < kControllerCount; ++k) {
      Run run;
      run.case_index = case_index;
      run.controller_index = k;
      run.overrides = case_index == 0 ? o1 : o2;
      run.params = RunParams(cases, case_index, k, run.overrides);
      runs.push_back(std::move(run));
    }
  }
  ExecuteRuns(runs, {}, jobs);
  return runs;
}

}  // namespace

const CalibrationFit& Calibration::Fit(const std::string& id) const {
  for (const CalibrationFit& f : fits)
    if (f.id == id) return f;
  throw std::logic_error("Calibration::Fit: no fit " + id);
}

std::unique_ptr<Calibration> ComputeCalibration(const Cases& cases, const std::string& out_dir, int jobs) {
  auto c = std::make_unique<Calibration>();
  const std::string dir = out_dir + "/calibration";
  EnsureWritableDir(dir);
  for (const FitSpec& spec : Specs()) {
    Params model = cases[spec.case_index];
    SetOption(model, "sim.method", "dopri5");
    if (spec.case_index == 1)
      for (const auto& [key, value] : MassOverrides(c->Fit("case1_rad"))) SetOption(model, key, value);
    c->fits.push_back(RunOneFit(spec, model, dir, jobs));
  }
  c->reproduced = Reproduce(cases, *c, jobs);
  fit::CoverageSettings coverage;
  coverage.repetitions = kCoverageRepetitions;
  coverage.threads = jobs;
  c->coverage = fit::RunCoverage(coverage);
  return c;
}

std::vector<std::pair<std::string, std::string>> CalibrationFiles(const Calibration& c) {
  std::vector<std::pair<std::string, std::string>> files;
  for (const CalibrationFit& f : c.fits) {
    nlohmann::ordered_json j = fit::FitJson(f.study.setup, f.study.families, f.study.problem, f.outcome);
    j["study"] = "calibration/" + f.id + ".ini";
    j.erase("wall_s");
    j.erase("threads");
    files.emplace_back("calibration/" + f.id + ".ini", f.ini);
    files.emplace_back("calibration/" + f.id + ".json", j.dump(2) + "\n");
  }
  nlohmann::ordered_json cov = fit::CoverageJson(c.coverage);
  cov.erase("fit_wall_s");
  cov.erase("longest_fit_s");  // the timings: the report is byte-identical between runs
  cov.erase("wall_s");
  for (auto& run : cov["runs"]) run.erase("fit_wall_s");
  files.emplace_back("calibration/coverage.json", cov.dump(2) + "\n");
  return files;
}

}  // namespace tra::paper

