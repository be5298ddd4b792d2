#include "fit/output.hpp"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <ostream>

#include "base/format.hpp"
#include "base/number.hpp"
#include "base/text.hpp"
#include "fit/evaluate.hpp"
#include "model/options.hpp"

namespace fs = std::filesystem;

namespace tra::fit {
namespace {

using Json = nlohmann::ordered_json;

Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json Vector(const std::vector<double>& v) {
  Json a = Json::array();
  for (double x : v) a.push_back(Number(x));
  return a;
}

Json Matrix(const std::vector<std::vector<double>>& m) {
  Json a = Json::array();
  for (const auto& row : m) a.push_back(Vector(row));
  return a;
}

Json AssignmentJson(const Assignment& a) {
  Json j = Json::object();
  for (const auto& [option, value] : a) j[option] = value;
  return j;
}

Json ParameterJson(const Parameter& p, const ParameterStats& s) {
  Json j;
  j["name"] = p.name;
  j["options"] = p.options;
  j["unit"] = p.unit;
  j["start"] = p.start;
  j["value"] = Number(s.value);
  j["lower"] = p.lower;
  j["upper"] = p.upper;
  j["identifiable"] = s.identifiable;
  j["std_error"] = s.identifiable ? Number(s.std_error) : Json(nullptr);
  j["ci95"] = s.identifiable ? Json::array({s.lower95, s.upper95}) : Json(nullptr);
  j["reason"] = s.reason.empty() ? Json(nullptr) : Json(s.reason);
  j["null_weight"] = s.null_weight;
  return j;
}

// Per data column: values, rms of the raw and of the weighted residuals, largest |raw|.
Json ResidualSummary(const Problem& problem, const CombinationFit& fit) {
  Json out = Json::array();
  if (!problem.data) return out;
  const DataSet& d = *problem.data;
  const std::vector<double> observed = ObservedValues(problem);
  std::vector<double> sum(d.columns.size()), wsum(d.columns.size()), max_abs(d.columns.size());
  size_t next = 0;
  for (size_t i = 0; i < d.t.size(); ++i) {
    for (size_t c = 0; c < d.columns.size(); ++c) {
      if (std::isnan(d.columns[c].values[i])) continue;
      const double raw = fit.at_best.simulated[next] - observed[next];
      sum[c] += raw * raw;
      wsum[c] += fit.at_best.residuals[next] * fit.at_best.residuals[next];
      max_abs[c] = std::fmax(max_abs[c], std::fabs(raw));
      ++next;
    }
  }
  for (size_t c = 0; c < d.columns.size(); ++c) {
    const double n = static_cast<double>(d.columns[c].measured);
    out.push_back({{"column", d.columns[c].column->name}, {"unit", d.columns[c].column->unit},
                   {"values", d.columns[c].measured}, {"rms", std::sqrt(sum[c] / n)},
                   {"rms_weighted", std::sqrt(wsum[c] / n)}, {"max_abs", max_abs[c]}});
  }
  return out;
}

Json TargetsJson(const Problem& problem, const CombinationFit& fit) {
  Json out = Json::array();
  const size_t first = problem.residual_count() - problem.targets.size();
  for (size_t i = 0; i < problem.targets.size(); ++i) {
    const Target& t = problem.targets[i];
    out.push_back({{"key", t.key},
                   {"value", t.value},
                   {"sigma", t.sigma},
                   {"sigma_given", t.sigma_given},
                   {"start", fit.at_start.ok ? Number(fit.at_start.simulated[first + i]) : Json(nullptr)},
                   {"fitted", Number(fit.at_best.simulated[first + i])},
                   {"residual", Number(fit.at_best.residuals[first + i])}});
  }
  return out;
}

Json StartsJson(const std::vector<StartResult>& starts) {
  Json out = Json::array();
  for (const StartResult& s : starts)
    out.push_back({{"start", s.start},
                   {"start_cost", Number(s.start_cost)},
                   {"x", s.x},
                   {"cost", Number(s.cost)},
                   {"evaluations", s.evaluations},
                   {"failed", s.failed},
                   {"stop", s.stop},
                   {"message", s.message.empty() ? Json(nullptr) : Json(s.message)}});
  return out;
}

}  // namespace

std::string NoiseTreatment(const RunModel& run) {
  if (run.base.continuous()) return "none (continuous controller)";
  if (run.noise) return "replayed from sensor.noise_file " + run.base.sensor.noise_file;
  return "generated from sensor.seed = " + std::to_string(run.base.sensor.seed) +
         " (the data's own noise counts as measurement error)";
}

Json CombinationJson(const Problem& problem, const CombinationFit& fit, const FitOptions& options) {
  Json j;
  j["assignment"] = AssignmentJson(fit.assignment);
  j["ok"] = fit.ok();
  j["cost_start"] = fit.at_start.ok ? Number(fit.at_start.cost) : Json(nullptr);
  j["cost"] = Number(fit.cost());
  j["best_start"] = fit.best;
  j["starts"] = StartsJson(fit.starts);
  if (!fit.ok()) return j;
  const Analysis& a = fit.analysis;
  j["parameters"] = Json::array();
  for (size_t p = 0; p < problem.parameters.size(); ++p)
    j["parameters"].push_back(ParameterJson(problem.parameters[p], a.parameters[p]));
  j["sigma"] = a.absolute_sigma ? "given" : "estimated";
  j["chi2"] = Number(a.chi2);
  j["residuals"] = a.residuals;
  j["rank"] = a.rank;
  j["dof"] = a.dof;
  j["residual_variance"] = Number(a.residual_variance);
  j["quantile95"] = Number(a.quantile);
  j["singular_values"] = Vector(a.singular_values);
  j["singular_vectors"] = Matrix(a.singular_vectors);
  j["condition_number"] = Number(a.condition_number);
  j["svd_tol"] = a.svd_tol;
  j["jacobian"] = {{"steps", fit.jacobian.steps}, {"schemes", fit.jacobian.schemes},
                   {"relative_step", options.jacobian_step}, {"evaluations", fit.jacobian.evaluations}};
  j["covariance"] = Matrix(a.covariance);
  j["correlation"] = Matrix(a.correlation);
  j["data_residuals"] = ResidualSummary(problem, fit);
  j["targets"] = TargetsJson(problem, fit);
  const StartResult& best = fit.starts[static_cast<size_t>(fit.best)];
  j["stop"] = {{"algorithm", options.algorithm}, {"reason", best.stop}, {"evaluations", best.evaluations}};
  j["notes"] = a.notes;
  return j;
}

Json FitJson(const Setup& setup, const FitFamilies& families, const Problem& problem, const FitOutcome& outcome) {
  Json j;
  j["study"] = setup.study_file;
  Json settings = Json(FitTable().Json(setup.options))["fit"];
  for (const config::RawGroup* g : {&families.lower, &families.upper, &families.sigma, &families.target})
    for (const config::Setting& s : g->settings()) settings[s.key.substr(4)] = s.value;
  j["settings"] = settings;
  j["runs"] = Json::array();
  for (const RunModel& r : problem.runs)
    j["runs"].push_back({{"name", r.name}, {"compare_data", r.compare_data}, {"noise", NoiseTreatment(r)}});
  if (problem.data) {
    Json columns = Json::array();
    for (size_t c = 0; c < problem.data->columns.size(); ++c)
      columns.push_back({{"name", problem.data->columns[c].column->name},
                         {"values", problem.data->columns[c].measured},
                         {"sigma", problem.column_sigma[c]},
                         {"sigma_given", static_cast<bool>(problem.column_sigma_given[c])}});
    j["data"] = {{"file", problem.data->path}, {"rows", problem.data->t.size()}, {"columns", columns}};
  }
  j["start"] = problem.Start();
  j["best_combination"] = outcome.best;
  j["result"] = CombinationJson(problem, outcome.Best(), setup.options);
  j["combinations"] = Json::array();
  for (const CombinationFit& c : outcome.combinations)
    j["combinations"].push_back({{"assignment", AssignmentJson(c.assignment)}, {"cost", Number(c.cost())},
                                 {"x", c.ok() ? Json(c.x()) : Json(nullptr)}});
  j["evaluations"] = outcome.evaluations;
  j["simulations"] = outcome.simulations;
  j["threads"] = outcome.threads;
  j["wall_s"] = outcome.wall_s;
  return j;
}

std::vector<std::pair<std::string, std::string>> FittedStudies(const Problem& problem, const FitOutcome& outcome) {
  const CombinationFit& fit = outcome.Best();
  std::vector<std::pair<std::string, std::string>> files;
  for (size_t r = 0; r < problem.runs.size(); ++r) {
    Params p = problem.RunParams(r, fit.assignment, fit.x());
    if (!p.sensor.noise_file.empty()) p.sensor.noise_file = fs::absolute(p.sensor.noise_file).lexically_normal().string();
    std::string head = "# tra fit: run " + problem.runs[r].name + " with the fitted values";
    head += fit.assignment.empty() ? "\n" : " (" + AssignmentText(fit.assignment) + ")\n";
    for (size_t j = 0; j < problem.parameters.size(); ++j) {
      const ParameterStats& s = fit.analysis.parameters[j];
      head += "# " + problem.parameters[j].name + " = " + FormatDouble(s.value) +
              (s.identifiable ? ", 95 % interval [" + Significant(s.lower95, 6) + ", " + Significant(s.upper95, 6) + "]"
                              : ": not identifiable (" + s.reason + ")") +
              "\n";
    }
    head += "# `tra simulate THIS_FILE --out DIR` reproduces the fitted run.\n";
    std::string name = problem.runs[r].name;
    for (char& ch : name)
      if (ch == '.') ch = '_';
    if (r == 0) files.emplace_back("fitted.ini", head + ToIni(p));
    if (problem.runs.size() > 1) files.emplace_back("fitted_" + name + ".ini", head + ToIni(p));
  }
  return files;
}

std::string ResidualsCsv(const Problem& problem, const CombinationFit& fit) {
  std::string csv = "what,t,observed,start,fitted,sigma,residual\n";
  const std::vector<double> observed = ObservedValues(problem), sigma = ResidualSigmas(problem);
  auto row = [&](const std::string& what, const std::string& t, size_t i) {
    csv += what + "," + t + "," + FormatDouble(observed[i]) + "," +
           (fit.at_start.ok ? FormatDouble(fit.at_start.simulated[i]) : std::string()) + "," +
           FormatDouble(fit.at_best.simulated[i]) + "," + FormatDouble(sigma[i]) + "," +
           FormatDouble(fit.at_best.residuals[i]) + "\n";
  };
  size_t next = 0;
  if (problem.data) {
    const DataSet& d = *problem.data;
    for (size_t i = 0; i < d.t.size(); ++i)
      for (const DataColumn& c : d.columns)
        if (!std::isnan(c.values[i])) row(c.column->name, FormatDouble(d.t[i]), next++);
  }
  for (const Target& t : problem.targets) row(t.key, "", next++);
  return csv;
}

void PrintOutcome(const Problem& problem, const FitOutcome& outcome, std::ostream& out) {
  const CombinationFit& fit = outcome.Best();
  const Analysis& a = fit.analysis;
  out << "  " << std::left << std::setw(22) << "parameter" << std::setw(14) << "start" << std::setw(16) << "fitted"
      << std::setw(34) << "95 % interval" << "bounds\n";
  for (size_t j = 0; j < problem.parameters.size(); ++j) {
    const Parameter& p = problem.parameters[j];
    const ParameterStats& s = a.parameters[j];
    const std::string interval =
        s.identifiable ? "[" + Significant(s.lower95, 6) + ", " + Significant(s.upper95, 6) + "]"
                       : std::string("not identifiable");
    out << "  " << std::setw(22) << Join(p.options, "+") << std::setw(14) << Significant(p.start, 8) << std::setw(16)
        << Significant(s.value, 10) << std::setw(34) << interval << "[" << Significant(p.lower, 6) << ", "
        << Significant(p.upper, 6) << "] " << p.unit << "\n";
    if (!s.identifiable) out << "      " << p.name << ": " << s.reason << "\n";
  }
  out << std::right;
  out << "  cost " << Significant(fit.at_start.cost, 6) << " (start) -> " << Significant(fit.cost(), 6) << " over "
      << a.residuals << " residuals, rank " << a.rank << ", " << a.dof << " degrees of freedom; sigma "
      << (a.absolute_sigma ? "given: chi2/dof = " + Significant(a.chi2 / static_cast<double>(a.dof), 4)
                           : "estimated: s^2 = " + Significant(a.residual_variance, 4))
      << "\n";
  out << "  singular values (range-scaled):";
  for (double s : a.singular_values) out << " " << Significant(s, 4);
  out << "; condition number " << Significant(a.condition_number, 4) << "\n";
  const StartResult& best = fit.starts[static_cast<size_t>(fit.best)];
  out << "  best of " << fit.starts.size() << " start(s): start " << fit.best << ", " << best.stop << " after "
      << best.evaluations << " evaluations\n";
  if (outcome.combinations.size() > 1) {
    for (size_t c = 0; c < outcome.combinations.size(); ++c)
      out << "  " << (static_cast<long>(c) == outcome.best ? "* " : "  ")
          << AssignmentText(outcome.combinations[c].assignment) << ": cost "
          << Significant(outcome.combinations[c].cost(), 6) << "\n";
  }
  out << "  " << outcome.evaluations << " evaluations (" << outcome.simulations << " simulations) in "
      << Significant(outcome.wall_s, 4) << " s on " << outcome.threads << " thread(s)\n";
}

}  // namespace tra::fit
