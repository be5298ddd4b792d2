#include "optimize/report_data.hpp"

#include <cmath>
#include <filesystem>

#include "base/errors.hpp"
#include "base/format.hpp"
#include "base/folder_lock.hpp"
#include "base/input_file.hpp"

using nlohmann::json;

namespace tra::optimize {
namespace {

// j[key] as a number; NaN when absent or null (a value that was not finite).
double Number(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : std::nan("");
}

std::optional<double> Optional(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}

// A present object that is not null.
const json* Object(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_object() ? &*it : nullptr;
}

std::map<std::string, double> Gains(const json& j) {
  std::map<std::string, double> out;
  for (auto it = j.begin(); it != j.end(); ++it) out[it.key()] = it->is_number() ? it->get<double>() : std::nan("");
  return out;
}

Change ChangeOf(const json& j) { return {Number(j, "start"), Number(j, "best"), Number(j, "change_pct")}; }

MetricChanges ChangesOf(const json& j) { return {ChangeOf(j.at("rmse_rad")), ChangeOf(j.at("effort")), ChangeOf(j.at("tv_u"))}; }

std::map<std::string, BoundsDoc> BoundsOf(const json& j) {
  std::map<std::string, BoundsDoc> out;
  for (auto it = j.begin(); it != j.end(); ++it)
    out[it.key()] = {Number(*it, "lower"), Number(*it, "upper"), it->at("unit").get<std::string>(),
                     it->value("best_flag", std::string())};
  return out;
}

std::vector<MarginsDoc> MarginsOf(const json& list) {
  std::vector<MarginsDoc> out;
  for (const auto& m : list) {
    MarginsDoc d;
    d.scenario = m.at("scenario").get<std::string>();
    d.linearised = m.at("linearised").get<bool>();
    if (!d.linearised) {
      d.reason = m.value("reason", std::string());
    } else {
      d.stable = m.at("stable").get<bool>();
      d.gain_margin_db = Optional(m, "gain_margin_db");
      d.phase_margin_deg = Optional(m, "phase_margin_deg");
      d.delay_margin_s = Optional(m, "delay_margin_s");
      d.lower_gain_margin_db = Optional(m, "lower_gain_margin_db");
      if (const auto e = m.find("stable_effectiveness"); e != m.end() && e->is_object()) {
        d.effectiveness_lower = Optional(*e, "lower");
        d.effectiveness_upper = Optional(*e, "upper");
      }
      d.conditionally_stable = m.value("conditionally_stable", false);
      d.peak_sensitivity = Number(m, "peak_sensitivity");
    }
    out.push_back(d);
  }
  return out;
}

// Reads DIR/FILE of each folder into T, named by its path relative to readme_dir.
template <class T>
std::vector<std::pair<std::string, T>> ReadFolders(const std::vector<std::string>& dirs, const std::string& file,
                                                   const std::string& flag, const std::string& readme_dir) {
  std::vector<std::pair<std::string, T>> out;
  for (const auto& d : dirs) {
    LockFolderForReading(d);
    const std::string path = d + "/" + file;
    std::string text;
    try {
      text = ReadInputFile(path, "result file");
    } catch (const UsageError& e) {
      throw UsageError(flag + ": cannot read " + path + ": " + e.what());
    }
    T doc;
    try {
      doc = json::parse(text).get<T>();
    } catch (const json::exception& e) {
      throw UsageError(flag + ": " + path + ": " + e.what());
    }
    const std::string rel = std::filesystem::path(d).lexically_relative(std::filesystem::path(readme_dir)).string();
    out.emplace_back(rel.empty() ? d : rel, std::move(doc));
  }
  return out;
}

}  // namespace

const FrontDoc* ParetoDoc::Front(const std::string& controller) const {
  for (const auto& f : fronts)
    if (f.controller == controller) return &f;
  return nullptr;
}

void from_json(const json& j, OptimizeResultDoc& r) {
  r.controller = j.at("controller").get<std::string>();
  r.gains = j.at("gains").get<std::vector<std::string>>();
  r.start_gains = Gains(j.at("start").at("gains"));
  r.best_gains = Gains(j.at("best").at("gains"));
  r.start_J = Number(j.at("start"), "J");
  r.best_J = Number(j.at("best"), "J");
  r.best_feasible = j.at("best").at("feasible").get<bool>();
  if (const json* c = Object(j, "chattering"))
    r.chattering = OptimizeResultDoc::Chattering{c->at("warning").get<bool>(), Number(*c, "tv_u_ratio"), Number(*c, "limit")};
  if (const json* g = Object(j, "global"))
    r.global = OptimizeResultDoc::Global{g->at("starts").get<long>(), g->at("distinct_optima").get<long>(),
                                         Number(*g, "J_best_optimum"), Number(*g, "J_worst_optimum")};
  if (const json* v = Object(j, "validation")) {
    OptimizeResultDoc::Validation d;
    d.samples = v->at("samples").get<long>();
    d.J_start = Number(*v, "J_start");
    d.J_best = Number(*v, "J_best");
    d.train_J_start = Number(*v, "train_J_start");
    d.train_J_best = Number(*v, "train_J_best");
    d.mean_cost_difference = Number(*v, "mean_cost_difference");
    const json& ci = v->at("ci95");
    d.ci_low = ci.at(0).is_number() ? ci.at(0).get<double>() : std::nan("");
    d.ci_high = ci.at(1).is_number() ? ci.at(1).get<double>() : std::nan("");
    d.validated = v->at("validated").get<bool>();
    r.validation = d;
  }
  const json& o = j.at("objective");
  r.objective = {o.at("statistic").get<std::string>(), o.at("normalize").get<std::string>(), Number(o, "std_k"),
                 Number(o, "w_rmse"), Number(o, "w_effort"), Number(o, "w_tv"), o.at("samples").get<long>()};
  for (const auto& s : j.at("scenarios"))
    r.scenarios.push_back({s.at("name").get<std::string>(), s.at("seeds").get<std::vector<long>>(), Number(s, "t_end"),
                           s.value("method", std::string())});
  const json& plan = j.at("plan");
  r.plan.main_algorithm = plan.at("main").at("algorithm").get<std::string>();
  r.plan.xtol_rel = Number(plan.at("main"), "xtol_rel");
  r.plan.max_evals = plan.at("main").at("max_evals").get<long>();
  if (const json* p = Object(plan, "polish")) {
    r.plan.polish_algorithm = p->at("algorithm").get<std::string>();
    r.plan.polish_max_evals = p->at("max_evals").get<long>();
  }
  {
    json design = {{"controller", j.at("controller")}, {"gains", j.at("gains")}, {"start", j.value("start", json())},
                   {"objective", o}, {"plan", plan}, {"uncertain", j.value("uncertain", json())},
                   {"starts", j.contains("global") && j.at("global").is_object() ? j.at("global").value("starts", json())
                                                                                 : json()}};
    json scenarios = json::array();
    for (const auto& s : j.at("scenarios"))
      scenarios.push_back({s.value("name", json()), s.value("seeds", json()), s.value("t_end", json()),
                           s.value("method", json()), s.value("reference", json())});
    design["scenarios"] = scenarios;
    for (const char* phase : {"main", "polish"})
      if (design["plan"].contains(phase) && design["plan"][phase].is_object()) design["plan"][phase].erase("max_evals");
    design["objective"].erase("normalizers");  // measured, not chosen (the same for equal scenarios)
    r.design_key = design.dump();
  }
  r.bounds = BoundsOf(j.at("bounds"));
  if (j.contains("widened_bounds"))
    for (const auto& w : j.at("widened_bounds"))
      r.widened.push_back({w.at("round").get<long>(), w.at("gain").get<std::string>(), w.at("side").get<std::string>(),
                           Number(w, "from"), Number(w, "to")});
  const json& improvement = j.at("improvement");
  for (auto it = improvement.begin(); it != improvement.end(); ++it)
    if (it.key() != "set") r.improvement.emplace_back(it.key(), ChangesOf(*it));
  r.set_improvement = ChangesOf(improvement.at("set"));
  if (const json* m = Object(j, "margins")) {
    r.start_margins = MarginsOf(m->at("start"));
    r.best_margins = MarginsOf(m->at("best"));
  }
  for (const auto& s : j.at("stages"))
    r.stages.push_back({s.at("phase").get<std::string>(), s.at("algorithm").get<std::string>(),
                        s.at("result").get<std::string>(), s.at("evaluations").get<long>(), Number(s, "wall_time_s")});
  if (j.contains("converged")) {
    r.converged = j.at("converged").get<bool>();
    r.convergence = j.at("convergence").at("text").get<std::string>();
  }
  r.evaluations = j.at("evaluations").get<long>();
  r.simulations = j.at("simulations").get<long>();
  r.failed_evaluations = j.at("failed_evaluations").get<long>();
  r.wall_time_s = Number(j, "wall_time_s");
  r.validation_wall_time_s = j.contains("validation_wall_time_s") ? Number(j, "validation_wall_time_s") : 0.0;
  r.threads = j.at("threads").get<int>();
  r.evaluations_per_second = Number(j, "evaluations_per_second");
  r.simulations_per_second = Number(j, "simulations_per_second");
  if (const json* u = Object(j, "uncertain")) {
    OptimizeResultDoc::Uncertain d;
    d.file = u->at("file").get<std::string>();
    d.sampling = u->at("sampling").get<std::string>();
    d.samples_per_scenario = u->at("samples_per_scenario").get<long>();
    d.seeds_per_sample = u->at("seeds_per_sample").get<long>();
    for (const auto& in : u->at("inputs")) d.inputs.push_back(in.at("option").get<std::string>());
    r.uncertain = d;
  }
  if (const json* c = Object(j, "crosscheck"))
    r.crosscheck = OptimizeResultDoc::Crosscheck{static_cast<long>(c->at("samples").size()),
                                                 Number(c->at("max_metric_difference"), "rmse_rad"),
                                                 c->at("passed").get<bool>()};
}

void from_json(const json& j, ParetoDoc& p) {
  p.trade = j.value("trade", std::string("effort"));  // a pareto.json written before pareto.trade: effort
  p.method = j.at("method").get<std::string>();
  p.points_per_controller = j.at("points_per_controller").get<long>();
  p.points_note = j.value("points_note", std::string());
  for (const auto& f : j.at("fronts")) {
    FrontDoc d;
    d.controller = f.at("controller").get<std::string>();
    d.bounds = BoundsOf(f.at("bounds"));
    for (const auto& s : f.at("scenarios")) d.scenarios.push_back(s.at("name").get<std::string>());
    d.seeds = f.value("seeds", 1L);
    d.algorithm = f.at("algorithm").get<std::string>();
    d.unconstrained_algorithm = f.at("unconstrained_algorithm").get<std::string>();
    const json& start = f.at("start");
    d.start_gains = Gains(start.at("gains"));
    d.start_rmse_deg = Number(start, "rmse_deg");
    d.start_effort = Number(start, "effort");
    d.start_tv_u = Number(start, "tv_u");
    for (const auto& pt : f.at("points")) {
      FrontPointDoc q;
      q.point = pt.at("point").get<long>();
      q.kind = pt.at("kind").get<std::string>();
      q.epsilon = Number(pt, "epsilon");
      q.feasible = pt.at("feasible").get<bool>();
      q.dominated = pt.at("dominated").get<bool>();
      if (pt.contains("dominated_by") && pt["dominated_by"].is_number()) q.dominated_by = pt["dominated_by"].get<long>();
      q.gains = Gains(pt.at("gains"));
      q.rmse_deg = Number(pt, "rmse_deg");
      q.effort = Number(pt, "effort");
      q.tv_u = Number(pt, "tv_u");
      q.seed_lo_deg = q.seed_hi_deg = std::nan("");
      if (pt.contains("rmse_deg_seed_range") && pt["rmse_deg_seed_range"][0].is_number()) {
        q.seed_lo_deg = pt["rmse_deg_seed_range"][0].get<double>();
        q.seed_hi_deg = pt["rmse_deg_seed_range"][1].get<double>();
      }
      q.converged = pt.value("converged", true);  // a pareto.json written before it: no verdict to show
      const json c = pt.value("convergence", json::object());
      if (!q.converged)
        q.convergence = c.at("stop_reason").get<std::string>() + ", J still falling " +
                         (c.at("relative_change").is_number() ? General(100 * c.at("relative_change").get<double>(), 3) + " %"
                                                              : std::string("(became feasible)")) +
                         " over the last " + std::to_string(c.at("window").get<long>()) + " evaluations";
      d.points.push_back(q);
    }
    d.evaluations = f.at("evaluations").get<long>();
    d.wall_time_s = Number(f, "wall_time_s");
    d.threads = f.at("threads").get<int>();
    p.fronts.push_back(std::move(d));
  }
  const char* key = p.tv() ? "equal_tv_u" : "equal_effort";
  const char* axis = p.tv() ? "tv_u" : "effort";
  if (j.contains(key))
    for (const auto& row : j.at(key)) p.equal.push_back({Number(row, axis), Number(row, "pid_rmse_deg"), Number(row, "aismc_rmse_deg")});
}

void from_json(const json& j, HeldOutSummaryDoc& s) {
  s.title = j.value("title", std::string());
  s.runs = j.at("runs").get<long>();
  const json& study = j.at("study");
  s.study_file = study.at("study_file").get<std::string>();
  s.seed = study.at("seed").get<long>();
  s.sampling = study.at("sampling").get<std::string>();
  for (const auto& c : study.at("fail_if")) s.fail_if.push_back(c.get<std::string>());
  if (study.contains("nominal") && study.at("nominal").contains("controller"))
    for (const auto& [key, value] : study.at("nominal").at("controller").items())
      if (value.is_number()) s.gains[key] = value.get<double>();
  if (study.contains("nominal")) {
    json plant = study.at("nominal");
    plant.erase("controller");
    s.case_key = plant.dump() + (study.contains("uncertain") ? study.at("uncertain").dump() : std::string());
    if (plant.contains("reference")) {
      const json& r = plant.at("reference");
      const std::string type = r.value("type", std::string());
      if (type == "constant")
        s.case_label = "constant " + General(r.value("value_deg", 0.0), 6) + " deg";
      else if (type == "cosine")
        s.case_label = "cosine " + General(r.value("amplitude_deg", 0.0), 6) + " deg, " + General(r.value("omega", 0.0), 6) +
                       " rad/s";
      else
        s.case_label = type;
      s.case_label += " reference from " + General(plant.value("sim", json::object()).value("phi0_deg", 0.0), 6) + " deg";
    }
  }
  const json& controllers = j.at("controllers");
  for (auto it = controllers.begin(); it != controllers.end(); ++it) {
    const json& m = it->at("metrics");
    const bool lost = it->contains("lost_control");
    const json& f = lost ? it->at("lost_control") : it->at("failure");
    if (lost) s.loss_rule = f.at("criterion").get<std::string>();
    HeldOutControllerDoc c;
    c.rmse_mean = Number(m.at("rmse_deg"), "mean");
    c.rmse_p50 = Number(m.at("rmse_deg"), "p50");
    c.rmse_p95 = Number(m.at("rmse_deg"), "p95");
    c.fail_probability = Number(f, "probability");
    c.fail_lo = f.at("wilson95").at(0).get<double>();
    c.fail_hi = f.at("wilson95").at(1).get<double>();
    c.tv_mean = Number(m.at("tv_u"), "mean");
    c.effort_mean = Number(m.at("effort"), "mean");
    s.controllers[it.key()] = c;
  }
}

std::vector<std::pair<std::string, OptimizeResultDoc>> ReadOptimizeResults(const std::vector<std::string>& dirs,
                                                                         const std::string& readme_dir) {
  return ReadFolders<OptimizeResultDoc>(dirs, "result.json", "--optimized", readme_dir);
}

std::vector<std::pair<std::string, HeldOutSummaryDoc>> ReadHeldOutSummaries(const std::vector<std::string>& dirs,
                                                                          const std::string& readme_dir,
                                                                          const std::string& option) {
  auto out = ReadFolders<HeldOutSummaryDoc>(dirs, "summary.json", option, readme_dir);
  for (auto& [dir, s] : out)
    if (s.title.empty()) s.title = dir;
  return out;
}

}  // namespace tra::optimize
