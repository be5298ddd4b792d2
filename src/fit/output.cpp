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

Json Pair(double lo, double hi) {
  return std::isfinite(lo) && std::isfinite(hi) ? Json::array({lo, hi}) : Json(nullptr);
}

Json ProfileSideJson(const ProfileSide& side) {
  return {{"limit", Number(side.limit)}, {"closed", side.closed},
          {"why", side.why.empty() ? Json(nullptr) : Json(side.why)}};
}

Json ProfileJson(const Profile& p) {
  Json points = Json::array();
  for (const ProfilePoint& q : p.points) points.push_back({Number(q.value), Number(q.chi2)});
  return {{"trigger", p.trigger}, {"lower", ProfileSideJson(p.lower)}, {"upper", ProfileSideJson(p.upper)},
          {"evaluations", p.evaluations}, {"points", points}};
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
  j["ci95"] = Pair(s.lower95, s.upper95);
  j["method"] = s.method.empty() ? Json(nullptr) : Json(s.method);
  j["std_error"] = Number(s.std_error);
  j["gauss_newton_ci95"] = Pair(s.gn_lower95, s.gn_upper95);
  j["gauss_newton_check"] = s.path_rise.empty() ? Json(nullptr) : Vector(s.path_rise);
  j["profile"] = s.profile.computed ? ProfileJson(s.profile) : Json(nullptr);
  j["reason"] = s.reason.empty() ? Json(nullptr) : Json(s.reason);
  j["null_weight"] = s.null_weight;
  return j;
}

Json ParametersJson(const Problem& problem, const Analysis& a) {
  Json out = Json::array();
  for (size_t p = 0; p < problem.parameters.size(); ++p) out.push_back(ParameterJson(problem.parameters[p], a.parameters[p]));
  return out;
}

Json DiagnosticsJson(const std::vector<ColumnDiagnostics>& diagnostics) {
  Json out = Json::array();
  for (const ColumnDiagnostics& d : diagnostics)
    out.push_back({{"column", d.column},
                   {"values", d.values},
                   {"lag1_autocorrelation", Number(d.lag1_autocorrelation)},
                   {"runs", {{"positive", d.runs.positive}, {"negative", d.runs.negative}, {"runs", d.runs.runs},
                             {"expected", Number(d.runs.expected)}, {"z", Number(d.runs.z)},
                             {"p_value", Number(d.runs.p_value)}}}});
  return out;
}

Json MisfitJson(const Analysis& a) {
  return {{"misfit", a.misfit},
          {"chi2", Number(a.chi2)},
          {"dof", a.dof},
          {"chi2_per_dof", Number(a.chi2_per_dof)},
          {"threshold", Number(a.misfit_threshold)},
          {"rule", "sigmas given and chi2/d above the 99.9 % point of chi2_d/d, d = max(dof, 1)"},
          {"scale", a.scale},
          {"residual_variance", Number(a.residual_variance)}};
}

// One distinct minimum in brief: its chi2, point, starts and intervals.
Json MinimumJson(const Problem& problem, const Minimum& m) {
  return {{"chi2", Number(m.cost())},
          {"x", m.x},
          {"starts", m.starts},
          {"checked", m.checked},
          {"scale", m.analysis.scale},
          {"parameters", ParametersJson(problem, m.analysis)},
          {"diagnostics", DiagnosticsJson(m.diagnostics)}};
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
      const double raw = fit.Best().at.simulated[next] - observed[next];
      sum[c] += raw * raw;
      wsum[c] += fit.Best().at.residuals[next] * fit.Best().at.residuals[next];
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
                   {"fitted", Number(fit.Best().at.simulated[first + i])},
                   {"residual", Number(fit.Best().at.residuals[first + i])}});
  }
  return out;
}

Json StartsJson(const std::vector<StartResult>& starts) {
  Json out = Json::array();
  for (const StartResult& s : starts)
    out.push_back({{"origin", s.origin},
                   {"start", s.start},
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
  const Minimum& best = fit.Best();
  const Analysis& a = best.analysis;
  j["misfit"] = MisfitJson(a);
  j["parameters"] = ParametersJson(problem, a);
  j["sigma"] = a.absolute_sigma ? "given" : "estimated";
  j["chi2"] = Number(a.chi2);
  j["residuals"] = a.residuals;
  j["rank"] = a.rank;
  j["dof"] = a.dof;
  j["residual_variance"] = Number(a.residual_variance);
  j["quantile95"] = Number(a.quantile);
  j["profile_threshold"] = Number(a.threshold);
  j["singular_values"] = Vector(a.singular_values);
  j["singular_vectors"] = Matrix(a.singular_vectors);
  j["condition_number"] = Number(a.condition_number);
  j["svd_tol"] = a.svd_tol;
  j["jacobian"] = {{"method", best.jacobian.method},
                   {"steps", best.jacobian.steps},
                   {"schemes", best.jacobian.schemes},
                   {"relative_step", options.jacobian_step},
                   {"evaluations", best.jacobian.evaluations},
                   {"differentiated_simulations", best.jacobian.differentiated}};
  if (!best.jacobian.why_differences.empty()) j["jacobian"]["why_differences"] = best.jacobian.why_differences;
  j["covariance"] = Matrix(a.covariance);
  j["correlation"] = Matrix(a.correlation);
  j["data_residuals"] = ResidualSummary(problem, fit);
  j["diagnostics"] = DiagnosticsJson(best.diagnostics);
  j["targets"] = TargetsJson(problem, fit);
  const StartResult& start = fit.starts[static_cast<size_t>(fit.best)];
  j["stop"] = {{"algorithm", options.algorithm}, {"reason", start.stop}, {"evaluations", start.evaluations}};
  j["minima"] = Json::array();
  for (const Minimum& m : fit.minima) j["minima"].push_back(MinimumJson(problem, m));
  j["notes"] = a.notes;
  return j;
}

Json FitJson(const Setup& setup, const FitFamilies& families, const Problem& problem, const FitOutcome& outcome) {
  Json j;
  j["study"] = setup.study_file;
  j["findings"] = Findings(problem, outcome);
  const Uniqueness& u = outcome.uniqueness;
  Json rivals = Json::array();
  for (const Rival& r : u.rivals)
    rivals.push_back({{"combination", r.combination}, {"minimum", r.minimum},
                      {"assignment", AssignmentJson(outcome.combinations[r.combination].assignment)},
                      {"delta_chi2", Number(r.delta_chi2)}, {"scaled", Number(r.scaled)}});
  j["unique"] = {{"unique", u.unique}, {"scale", u.scale}, {"threshold", u.threshold}, {"rule", UniquenessRule()},
                 {"rivals", rivals}};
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
                                 {"x", c.ok() ? Json(c.x()) : Json(nullptr)},
                                 {"minima", c.ok() ? Json(c.minima.size()) : Json(0)}});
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
      const ParameterStats& s = fit.Best().analysis.parameters[j];
      head += "# " + problem.parameters[j].name + " = " + FormatDouble(s.value) + IntervalText(s) + "\n";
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
           FormatDouble(fit.Best().at.simulated[i]) + "," + FormatDouble(sigma[i]) + "," +
           FormatDouble(fit.Best().at.residuals[i]) + "\n";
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

std::string IntervalText(const ParameterStats& s) {
  std::string text;
  if (std::isfinite(s.lower95) && std::isfinite(s.upper95))
    text = ", 95 % interval [" + Significant(s.lower95, 6) + ", " + Significant(s.upper95, 6) + "] (" + s.method + ")";
  if (!s.identifiable) text += ": not identifiable (" + s.reason + ")";
  return text;
}

std::vector<std::string> Findings(const Problem& problem, const FitOutcome& outcome) {
  std::vector<std::string> lines;
  const Minimum& best = outcome.Best().Best();
  const Analysis& a = best.analysis;
  const long d = std::max(a.dof, 1L);
  if (a.misfit)
    lines.push_back("MISFIT: chi2 = " + Significant(a.chi2, 6) + " over " + std::to_string(a.dof) +
                    " degree(s) of freedom (chi2/" + std::to_string(d) + " = " +
                    Significant(a.chi2 / static_cast<double>(d), 4) + ") is above " +
                    Significant(a.misfit_threshold, 4) + ", the 99.9 % point of chi2_" + std::to_string(d) + "/" +
                    std::to_string(d) + ": the model does not explain the data within the sigmas given. " +
                    (a.scale == "scaled"
                         ? "The intervals are scaled by s^2 = chi2/dof = " + Significant(a.residual_variance, 4) +
                               " (Student t, " + std::to_string(a.dof) + " degree(s) of freedom)."
                         : std::string("No degree of freedom is left to scale the intervals: none is given.")));
  const Uniqueness& u = outcome.uniqueness;
  if (!u.unique) {
    std::string line = "NOT UNIQUE: " + std::to_string(u.rivals.size()) + " other minim" +
                       (u.rivals.size() == 1 ? "um" : "a") + " explain" + (u.rivals.size() == 1 ? "s" : "") +
                       " the data about as well as the best (chi2 within " + Significant(u.threshold, 3) +
                       " x s^2 = " + Significant(u.threshold * u.scale, 4) + " of it): ";
    std::vector<std::string> items;
    for (const Rival& r : u.rivals) {
      const CombinationFit& c = outcome.combinations[r.combination];
      const Minimum& m = c.minima[r.minimum];
      std::string item = (c.assignment.empty() ? "" : AssignmentText(c.assignment) + ", ");
      for (size_t j = 0; j < problem.parameters.size(); ++j)
        item += (j ? ", " : "") + problem.parameters[j].name + " = " + Significant(m.x[j], 6);
      items.push_back(item + " (chi2 +" + Significant(r.delta_chi2, 3) + ")");
    }
    lines.push_back(line + Join(items, "; "));
  }
  std::vector<std::string> not_identified;
  for (size_t j = 0; j < problem.parameters.size(); ++j)
    if (!a.parameters[j].identifiable) not_identified.push_back(problem.parameters[j].name);
  if (!not_identified.empty()) lines.push_back("not identifiable: " + Join(not_identified));
  return lines;
}

namespace {

std::string IntervalCell(const ParameterStats& s) {
  if (!std::isfinite(s.lower95) || !std::isfinite(s.upper95)) return "none";
  return "[" + Significant(s.lower95, 6) + ", " + Significant(s.upper95, 6) + "]";
}

void PrintParameters(const Problem& problem, const Minimum& m, std::ostream& out) {
  const Analysis& a = m.analysis;
  out << "  " << std::left << std::setw(22) << "parameter" << std::setw(14) << "start" << std::setw(16) << "fitted"
      << std::setw(28) << "95 % interval" << std::setw(14) << "method" << "bounds\n";
  for (size_t j = 0; j < problem.parameters.size(); ++j) {
    const Parameter& p = problem.parameters[j];
    const ParameterStats& s = a.parameters[j];
    out << "  " << std::setw(22) << Join(p.options, "+") << std::setw(14) << Significant(p.start, 8) << std::setw(16)
        << Significant(s.value, 10) << std::setw(28) << IntervalCell(s) << std::setw(14)
        << (s.method.empty() ? "-" : s.method.substr(0, s.method.find(','))) << "[" << Significant(p.lower, 6) << ", "
        << Significant(p.upper, 6) << "] " << p.unit << "\n";
    if (!s.identifiable) out << "      " << p.name << ": not identifiable: " << s.reason << "\n";
    if (s.profile.computed) out << "      " << p.name << ": profiled (" << s.profile.trigger << ")\n";
  }
  out << std::right;
}

void PrintDiagnostics(const Minimum& m, std::ostream& out) {
  for (const ColumnDiagnostics& d : m.diagnostics) {
    out << "  residuals " << d.column << ": lag-1 autocorrelation " << Significant(d.lag1_autocorrelation, 3)
        << ", runs " << d.runs.runs << " (expected " << Significant(d.runs.expected, 5) << ", z "
        << Significant(d.runs.z, 3) << ", p = " << Significant(d.runs.p_value, 3) << ")";
    if (d.runs.p_value < 0.001) out << ": not independent";
    out << "\n";
  }
}

void PrintMinima(const Problem& problem, const FitOutcome& outcome, std::ostream& out) {
  size_t count = 0;
  for (const CombinationFit& c : outcome.combinations) count += c.minima.size();
  if (count <= 1) return;
  out << "  " << count << " distinct minima (each outside the others' 95 % intervals), by combination:\n";
  for (size_t ci = 0; ci < outcome.combinations.size(); ++ci) {
    const CombinationFit& c = outcome.combinations[ci];
    for (size_t mi = 0; mi < c.minima.size(); ++mi) {
      const Minimum& m = c.minima[mi];
      out << "    " << (static_cast<long>(ci) == outcome.best && mi == 0 ? "* " : "  ")
          << (c.assignment.empty() ? "" : AssignmentText(c.assignment) + ": ") << "chi2 " << Significant(m.cost(), 6)
          << " from " << m.starts.size() << " start(s):";
      for (size_t j = 0; j < problem.parameters.size(); ++j)
        out << (j ? ", " : " ") << problem.parameters[j].name << " = " << Significant(m.x[j], 6) << " "
            << IntervalCell(m.analysis.parameters[j]);
      out << "\n";
    }
  }
}

}  // namespace

void PrintOutcome(const Problem& problem, const FitOutcome& outcome, std::ostream& out) {
  const CombinationFit& fit = outcome.Best();
  const Minimum& best = fit.Best();
  const Analysis& a = best.analysis;
  for (const std::string& line : Findings(problem, outcome)) out << "  " << line << "\n";
  PrintParameters(problem, best, out);
  out << "  cost " << Significant(fit.at_start.cost, 6) << " (start) -> " << Significant(fit.cost(), 6) << " over "
      << a.residuals << " residuals, rank " << a.rank << ", " << a.dof << " degrees of freedom; sigma "
      << (a.absolute_sigma ? "given: chi2/dof = " + Significant(a.chi2_per_dof, 4) : std::string("estimated"))
      << "; intervals: " << a.scale
      << (std::isfinite(a.residual_variance) ? " (s^2 = " + Significant(a.residual_variance, 4) + ")" : std::string())
      << "\n";
  out << "  singular values (range-scaled):";
  for (double s : a.singular_values) out << " " << Significant(s, 4);
  out << "; condition number " << Significant(a.condition_number, 4) << "\n";
  out << "  Jacobian: "
      << (best.jacobian.method == "sensitivity"
              ? "exact (the runs' derivatives, " + std::to_string(best.jacobian.differentiated) + " differentiated simulations)"
              : "central differences (" + std::to_string(best.jacobian.evaluations) + " evaluations)" +
                    (best.jacobian.why_differences.empty() ? std::string()
                                                           : ": no exact one, " + best.jacobian.why_differences))
      << "\n";
  PrintDiagnostics(best, out);
  for (const std::string& note : a.notes) out << "  note: " << note << "\n";
  const StartResult& start = fit.starts[static_cast<size_t>(fit.best)];
  out << "  best of " << fit.starts.size() << " start(s): start " << fit.best << ", " << start.stop << " after "
      << start.evaluations << " evaluations\n";
  PrintMinima(problem, outcome, out);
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
