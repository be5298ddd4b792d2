#include "fit/setup.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

#include "base/errors.hpp"
#include "base/number.hpp"
#include "base/text.hpp"
#include "io/noise_file.hpp"
#include "io/study.hpp"
#include "model/noise.hpp"
#include "model/options.hpp"
#include "model/plant.hpp"
#include "model/params_of.hpp"

namespace fs = std::filesystem;

namespace tra::fit {
namespace {

// "FILE:LINE: " when `key` came from the study file, else "".
std::string Where(const config::Settings& inv, const std::string& key) {
  const config::Setting* s = inv.Find(key);
  return s && s->from_file() ? s->source + ": " : std::string();
}

// "SOURCE: " of an open-ended setting: "FILE:LINE: " or "--KEY: ".
std::string Where(const config::Setting& s) { return s.source + ": "; }

double ParseValue(const config::Setting& s) {
  try {
    return ParseDouble(s.key, s.value);
  } catch (const std::invalid_argument& e) {
    throw UsageError((s.from_file() ? Where(s) : std::string("--")) + e.what());
  }
}

// The case files of the targets (or the study itself), each with the command line's model options.
void LoadCases(const config::Settings& inv, const FitOptions& options, const Params& study, Setup& setup) {
  for (const config::Setting& s : inv.command_line)
    if (FindOption(s.key)) setup.model_overrides.emplace_back(s.key, s.value);
  if (options.cases.empty()) {
    setup.case_names.push_back("study");
    setup.cases.push_back(study);
    return;
  }
  std::map<std::string, int> seen;
  for (const std::string& file : options.cases) {
    Params p;
    try {
      p = LoadStudyFile(file);
      for (const auto& [key, value] : setup.model_overrides) SetOption(p, key, value);
    } catch (const std::exception& e) {
      throw UsageError(Where(inv, "fit.cases") + "fit.cases: " + e.what());
    }
    std::string stem = fs::path(file).stem().string();
    const int count = ++seen[stem];
    setup.case_names.push_back(count == 1 ? stem : stem + "_" + std::to_string(count));
    setup.cases.push_back(p);
  }
}

// The bound `which` ("lower"/"upper") of parameter `name`: required, and within the rule of every option it sets.
double Bound(const FitFamilies& families, const std::string& which, const Parameter& par, const Params& base) {
  const config::RawGroup& group = which == "lower" ? families.lower : families.upper;
  const std::string key = "fit." + which + "." + par.name;
  for (const config::Setting& s : group.settings()) {
    if (s.key != key) continue;
    const double v = ParseValue(s);
    for (const std::string& option : par.options) {
      Params p = base;
      const ParamsOption* o = FindOption(option);
      o->set(p, FormatDouble(v));
      try {
        o->check(p);
      } catch (const config::InvalidOption& e) {
        throw UsageError(Where(s) + key + " = " + FormatDouble(v) + " is outside the rule of " + option + ": " +
                         e.what());
      }
    }
    return v;
  }
  throw UsageError(key + " is required: every fitted parameter needs a lower and an upper bound (fit.lower." +
                   par.name + ", fit.upper." + par.name + ")");
}

Parameter ParseParameter(const config::Settings& inv, const std::string& item, const FitFamilies& families,
                         const Params& base) {
  const std::string where = Where(inv, "fit.params") + "fit.params: ";
  Parameter par;
  par.options = SplitList(item, '+');
  if (par.options.empty()) throw UsageError(where + "empty parameter '" + item + "'");
  par.name = par.options.front();
  for (const std::string& option : par.options) {
    const ParamsOption* o = FindOption(option);
    if (!o) throw UsageError(where + "unknown option '" + option + "' (any numeric option of tra simulate)");
    if (!o->json(base).is_number_float()) {
      const std::string kind = o->choices.empty() ? "a number" : "a number (" + o->choices + ")";
      throw UsageError(where + option + " is not " + kind + ": it cannot be fitted" +
                       (o->choices.empty() ? "" : "; give its values to fit.enumerate=" + option + ":" + o->choices));
    }
  }
  par.unit = FindOption(par.name)->unit;
  par.start = FindOption(par.name)->json(base).get<double>();
  par.lower = Bound(families, "lower", par, base);
  par.upper = Bound(families, "upper", par, base);
  if (!(par.lower < par.upper))
    throw UsageError("fit.lower." + par.name + " = " + FormatDouble(par.lower) + " must be below fit.upper." +
                     par.name + " = " + FormatDouble(par.upper));
  if (par.start < par.lower || par.start > par.upper)
    throw UsageError("the bounds [" + FormatDouble(par.lower) + ", " + FormatDouble(par.upper) + "] of " + par.name +
                     " (fit.lower." + par.name + ", fit.upper." + par.name + ") exclude its start " +
                     FormatDouble(par.start) + ", the study's value");
  return par;
}

void ParseParameters(const config::Settings& inv, const FitOptions& options, const FitFamilies& families,
                     const Params& base, Problem& problem) {
  if (options.params.empty())
    throw UsageError(Where(inv, "fit.params") +
                     "fit.params must name at least one option to fit (e.g. fit.params=mass.J_m,mass.mu_k+mass.mu_s)");
  std::vector<std::string> seen;
  for (const std::string& item : options.params) {
    problem.parameters.push_back(ParseParameter(inv, item, families, base));
    for (const std::string& option : problem.parameters.back().options) {
      if (std::find(seen.begin(), seen.end(), option) != seen.end())
        throw UsageError(Where(inv, "fit.params") + "fit.params: " + option + " is fitted twice");
      seen.push_back(option);
    }
  }
  for (const config::RawGroup* group : {&families.lower, &families.upper}) {
    for (const config::Setting& s : group->settings()) {
      const std::string name = s.key.substr(group->prefix().size());
      bool fitted = false;
      for (const Parameter& p : problem.parameters) fitted = fitted || p.name == name;
      if (!fitted)
        throw UsageError(Where(s) + s.key + ": " + name + " is not the first option of a parameter of fit.params");
    }
  }
}

// The range of a sigma and of a target: with data values within +-1e15 (fit/data.cpp), every weighted
// residual stays below about 1e27 and chi2 finite.
constexpr double kSmallestSigma = 1e-12;
constexpr double kLargestSigmaOrTarget = 1e15;

// CASE.CONTROLLER.METRIC: the metric after the last dot, the controller before it, the case the rest.
struct TargetKey {
  std::string case_name, controller, metric;
};

TargetKey SplitTargetKey(const config::Setting& s, const std::string& key) {
  const size_t last = key.rfind('.');
  const size_t middle = last == std::string::npos || last == 0 ? std::string::npos : key.rfind('.', last - 1);
  if (middle == std::string::npos || middle == 0)
    throw UsageError(Where(s) + s.key + ": a target is fit.target.CASE.CONTROLLER.METRIC (e.g. "
                                        "fit.target.case1.pid.rmse_rad)");
  return {key.substr(0, middle), key.substr(middle + 1, last - middle - 1), key.substr(last + 1)};
}

// The run of (case, controller), added when first needed.
size_t RunOf(const Setup& setup, size_t case_index, const std::string& controller, Problem& problem) {
  const std::string name = setup.case_names[case_index] + "." + controller;
  for (size_t r = 0; r < problem.runs.size(); ++r)
    if (problem.runs[r].name == name) return r;
  RunModel run;
  run.name = name;
  run.base = setup.cases[case_index];
  SetOption(run.base, "controller.type", controller);
  problem.runs.push_back(run);
  return problem.runs.size() - 1;
}

void ParseTargets(const FitFamilies& families, const Setup& setup, Problem& problem) {
  const std::vector<std::string>& metrics = TargetMetricNames();
  for (const config::Setting& s : families.target.settings()) {
    const TargetKey k = SplitTargetKey(s, s.key.substr(families.target.prefix().size()));
    const auto c = std::find(setup.case_names.begin(), setup.case_names.end(), k.case_name);
    if (c == setup.case_names.end())
      throw UsageError(Where(s) + s.key + ": unknown case '" + k.case_name + "' (cases: " + Join(setup.case_names) +
                       (setup.case_names.size() == 1 && setup.case_names[0] == "study"
                            ? "; name study files in fit.cases to use theirs"
                            : "") +
                       ")");
    if (k.controller != "pid" && k.controller != "aismc")
      throw UsageError(Where(s) + s.key + ": unknown controller '" + k.controller + "' (pid|aismc)");
    if (std::find(metrics.begin(), metrics.end(), k.metric) == metrics.end())
      throw UsageError(Where(s) + s.key + ": unknown metric '" + k.metric + "' (" + Join(metrics, "|") + ")");
    const Params& p = setup.cases[static_cast<size_t>(c - setup.case_names.begin())];
    if ((k.metric == "overshoot_pct" || k.metric == "settling_time") && p.reference.type != ReferenceType::kConstant)
      throw UsageError(Where(s) + s.key + ": " + k.metric + " is defined for a constant reference only, and case " +
                       k.case_name + " tracks a cosine (peak_error_pct is defined for both)");
    Target t;
    t.key = k.case_name + "." + k.controller + "." + k.metric;
    t.metric = k.metric;
    t.value = ParseValue(s);
    if (t.value < 0)
      throw UsageError(Where(s) + s.key + " must be >= 0 (" + k.metric + " is never negative), is " +
                       FormatDouble(t.value));
    if (!(t.value <= kLargestSigmaOrTarget))
      throw UsageError(Where(s) + s.key + " must be <= " + FormatDouble(kLargestSigmaOrTarget) + ", is " +
                       FormatDouble(t.value));
    t.run = RunOf(setup, static_cast<size_t>(c - setup.case_names.begin()), k.controller, problem);
    problem.targets.push_back(t);
  }
}

void ParseSigmas(const FitFamilies& families, Problem& problem) {
  if (problem.data) {
    problem.column_sigma.assign(problem.data->columns.size(), 1.0);
    problem.column_sigma_given.assign(problem.data->columns.size(), false);
  }
  for (const config::Setting& s : families.sigma.settings()) {
    const std::string name = s.key.substr(families.sigma.prefix().size());
    const double v = ParseValue(s);
    if (!(v >= kSmallestSigma && v <= kLargestSigmaOrTarget))
      throw UsageError(Where(s) + s.key + " must be in [" + FormatDouble(kSmallestSigma) + ", " +
                       FormatDouble(kLargestSigmaOrTarget) + "] (a noise level in the column's or metric's unit), is " +
                       FormatDouble(v));
    bool used = false;
    for (size_t c = 0; problem.data && c < problem.data->columns.size(); ++c) {
      if (name != problem.data->columns[c].column->name) continue;
      problem.column_sigma[c] = v;
      problem.column_sigma_given[c] = used = true;
    }
    for (Target& t : problem.targets) {
      if (t.key != name) continue;
      t.sigma = v;
      t.sigma_given = used = true;
    }
    if (!used)
      throw UsageError(Where(s) + s.key + ": '" + name + "' is neither a column of the data (fit.data) nor a target");
  }
}

void ParseEnumeration(const config::Settings& inv, const FitOptions& options, Problem& problem) {
  const std::string where = Where(inv, "fit.enumerate") + "fit.enumerate: ";
  for (const std::string& item : SplitList(options.enumerate, ';')) {
    const size_t colon = item.find(':');
    Enumerated e;
    e.option = Trim(item.substr(0, colon));
    if (colon == std::string::npos) throw UsageError(where + "'" + item + "' is not OPTION:v1|v2|...");
    e.values = SplitList(item.substr(colon + 1), '|');
    const ParamsOption* o = FindOption(e.option);
    if (!o) throw UsageError(where + "unknown option '" + e.option + "'");
    if (e.values.empty()) throw UsageError(where + e.option + " has no values");
    if (e.option == "controller.type" && !problem.targets.empty())
      throw UsageError(where + "controller.type is set by each target's key (fit.target.CASE.CONTROLLER.METRIC)");
    for (const Parameter& par : problem.parameters)
      for (const std::string& fitted : par.options)
        if (fitted == e.option) throw UsageError(where + e.option + " is also in fit.params");
    for (const Enumerated& other : problem.enumerated)
      if (other.option == e.option) throw UsageError(where + e.option + " is given twice");
    for (const std::string& v : e.values) {
      Params p;
      try {
        o->set(p, v);
      } catch (const std::invalid_argument& ex) {
        throw UsageError(where + ex.what());
      }
    }
    problem.enumerated.push_back(e);
  }
}

// The data file against the study, and the noise of every run that replays a file.
void LoadInputs(const FitOptions& options, const Params& study, Problem& problem) {
  if (!options.data.empty()) {
    problem.data = ReadDataFile(options.data);
    CheckTimes(*problem.data, static_cast<double>(study.GridIntervals()) * study.GridStep());
    RunModel run;
    run.name = "study";
    run.base = study;
    run.compare_data = true;
    problem.runs.insert(problem.runs.begin(), run);
    for (Target& t : problem.targets) ++t.run;
  }
  for (RunModel& run : problem.runs) {
    if (run.base.continuous() || run.base.sensor.noise_file.empty()) continue;
    run.noise = std::make_shared<const std::vector<NoiseSample>>(AsUsage(run.name + ": ", [&] {
      return ReadNoiseFile(run.base.sensor.noise_file, run.base.GridIntervals() + 1);
    }));
  }
}

// Every run validates at the start in every combination.
void CheckStart(const config::Settings& inv, const Problem& problem) {
  const std::vector<double> x0 = problem.Start();
  for (const Assignment& a : problem.Combinations()) {
    for (size_t r = 0; r < problem.runs.size(); ++r) {
      try {
        problem.RunParams(r, a, x0);
      } catch (const config::InvalidOption& e) {
        // The study's own values name their line; a case file's are named by the run.
        const config::Setting* s = problem.runs[r].name == "study" ? inv.Find(e.option()) : nullptr;
        const std::string prefix = s && s->from_file() ? s->source + ": " : problem.runs[r].name + ": ";
        throw UsageError(prefix + (a.empty() ? "" : "with " + AssignmentText(a) + ", ") + "at the start: " +
                         e.what());
      }
    }
  }
}

}  // namespace

Problem BuildProblem(const config::Settings& invocation, FitOptions options, const FitFamilies& families,
                     const Params& study, Setup* setup_out) {
  Setup setup;
  setup.options = options;
  setup.study = study;
  setup.study_file = invocation.study_file;
  invocation.Check([&] { options.Validate(); });
  invocation.Check([&] {
    RefuseSensitivity(study, "tra fit");
    study.Validate();
  });
  LoadCases(invocation, options, study, setup);
  Problem problem;
  problem.peak_after = options.peak_after;
  // The start: the study's values for a data fit, else the first case's.
  ParseParameters(invocation, options, families, options.data.empty() ? setup.cases.front() : study, problem);
  ParseTargets(families, setup, problem);
  LoadInputs(options, study, problem);
  ParseSigmas(families, problem);
  ParseEnumeration(invocation, options, problem);
  if (!problem.data && problem.targets.empty())
    throw UsageError("nothing to fit: give a data file (fit.data) or targets (fit.target.CASE.CONTROLLER.METRIC)");
  CheckStart(invocation, problem);
  if (setup_out) *setup_out = std::move(setup);
  return problem;
}

FitInputs::FitInputs() : model_(ModelOptions(), params), fit_(FitTable(), options) {
  groups_ = {&model_, &fit_};
  for (config::Group* g : families.Groups()) groups_.push_back(g);
}

FitStudy BuildStudy(const config::Settings& loaded, const FitInputs& inputs) {
  FitStudy study;
  study.families = inputs.families;
  study.problem = BuildProblem(loaded, inputs.options, study.families, inputs.params, &study.setup);
  return study;
}

FitStudy LoadFitStudy(const std::string& path) {
  FitInputs inputs;
  config::Settings loaded;
  loaded.study_file = path;
  loaded.Load(inputs.Groups());
  return BuildStudy(loaded, inputs);
}

}  // namespace tra::fit
