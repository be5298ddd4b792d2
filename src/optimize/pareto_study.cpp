#include "optimize/pareto_study.hpp"

#include <filesystem>
#include <fstream>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/format.hpp"
#include "base/parallel.hpp"
#include "base/progress.hpp"
#include "model/params.hpp"
#include "optimize/figures.hpp"
#include "optimize/output.hpp"

namespace tra::optimize {
namespace {

// The figure's series of one front: its non-dominated points, the others, and the study's gains.
FrontSeries Series(const ParetoFront& f) {
  FrontSeries s;
  s.label = f.controller == ControllerType::kPid ? "PID" : "AISMC";
  s.color = f.controller == ControllerType::kPid ? "#1f4e9e" : "#c0392b";
  for (const auto* p : f.Front())
    s.front.push_back({f.Cost(p->set), RadToDeg(p->set.rmse_rad), RadToDeg(p->rmse_seed_lo), RadToDeg(p->rmse_seed_hi)});
  for (const auto& p : f.points)
    if (!p.feasible || p.dominated)
      s.others.push_back({f.Cost(p.set), RadToDeg(p.set.rmse_rad), RadToDeg(p.rmse_seed_lo), RadToDeg(p.rmse_seed_hi)});
  double lo = 0, hi = 0;
  SeedRange(f.problem, f.start, lo, hi);
  s.start = {f.Cost(f.start_set), RadToDeg(f.start_set.rmse_rad), RadToDeg(lo), RadToDeg(hi)};
  const Params defaults;
  bool paper = true;
  for (size_t i = 0; i < f.problem.gains.size(); ++i)
    paper = paper && f.start.x[i] == GetGain(*f.problem.gains[i], defaults.controller);
  s.start_label = paper ? "paper's gains" : "study's gains";
  return s;
}

void DrawFronts(const std::vector<ParetoFront>& fronts, const std::string& dir, const std::string& gnuplot) {
  std::vector<FrontSeries> series;
  for (const auto& f : fronts) series.push_back(Series(f));
  std::string scen;
  for (const auto& s : fronts.front().problem.scenarios) scen += (scen.empty() ? "" : " + ") + s.name;
  const bool tv = fronts.front().tv;
  DrawFigure(ParetoFigure(series,
                          std::string(tv ? "RMSE against TV(u)" : "RMSE against effort") + ", optimised fronts (" + scen +
                              ", " + std::to_string(fronts.front().problem.seeds) + " seed(s) each)",
                          tv ? "mean total variation of u over the scenario set [rad/s²]"
                             : "mean effort ∫u² dt over the scenario set [rad²/s³]"),
             dir, gnuplot);
}

}  // namespace

ParetoStudy PrepareParetoStudy(const config::Settings& invocation, const OptimizeOptions& options,
                               const ParetoOptions& pareto, const Params& study,
                               const std::vector<std::string>& default_scenarios) {
  ParetoStudy p;
  p.setup = MakeSetup(invocation, options, study, default_scenarios);
  p.pareto = pareto;
  invocation.Check([&] { p.pareto.Validate(); });
  AsUsage("", [&] { return CheckAlgorithm("pareto.algorithm", p.pareto.algorithm, true); });
  for (const auto& name : p.pareto.controllers) {
    const ControllerType type = name == "pid" ? ControllerType::kPid : ControllerType::kAismc;
    std::vector<std::string> params;
    for (const auto& g : p.setup.options.params)
      if (FindGain(g)->controller == type) params.push_back(g);
    p.problems.push_back(LoadProblem(p.setup, type, params));
    // Refuses a bad objective before any work.
    AsUsage("", [&] { return MakeObjectiveSpec(p.setup.options, p.problems.back()); });
  }
  return p;
}

namespace {

std::vector<std::pair<std::string, nlohmann::json>> ReadFolderJson(const std::vector<std::string>& dirs,
                                                                   const std::string& file, const std::string& flag,
                                                                   const std::string& readme_dir) {
  std::vector<std::pair<std::string, nlohmann::json>> out;
  for (const auto& d : dirs) {
    std::ifstream in(d + "/" + file);
    if (!in) throw UsageError(flag + ": cannot read " + d + "/" + file);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw UsageError(flag + ": " + d + "/" + file + ": " + e.what());
    }
    const std::string rel = std::filesystem::path(d).lexically_relative(std::filesystem::path(readme_dir)).string();
    out.emplace_back(rel.empty() ? d : rel, j);
  }
  return out;
}

}  // namespace

std::vector<std::pair<std::string, nlohmann::json>> ReadOptimizeResults(const std::vector<std::string>& dirs,
                                                                        const std::string& readme_dir) {
  return ReadFolderJson(dirs, "result.json", "--optimized", readme_dir);
}

std::vector<std::pair<std::string, nlohmann::json>> ReadHeldOutSummaries(const std::vector<std::string>& dirs,
                                                                         const std::string& readme_dir) {
  return ReadFolderJson(dirs, "summary.json", "--heldout", readme_dir);
}

std::string ParetoFingerprint(const ParetoStudy& study) {
  Setup setup = study.setup;
  setup.options.threads = 0;
  std::string text = ParetoTable().Ini(study.pareto);
  for (const auto& problem : study.problems) {
    text += SetupIni(setup, problem, "");
    for (size_t s = 0; s < problem.scenarios.size(); ++s) text += StudyIni(problem, s, problem.start, "");
  }
  return text;
}

ParetoResult RunParetoStudy(ParetoStudy& study, std::ostream& err, StopFn stop,
                            const FrontAnswers& answers) {
  const int threads = ResolveThreads(static_cast<int>(study.setup.options.threads));
  ParetoResult result;
  for (auto& problem : study.problems) {
    Progress progress(err, Progress::Auto(err), std::string("tra pareto ") + ControllerName(problem.controller), 0,
                      "evaluations");
    ProgressFn on_eval;
    if (progress.enabled())
      on_eval = [&progress](const std::vector<Evaluation>& h, long best) {
        progress.Update(h.size(), h.back().phase + ", best J " + Significant(h[static_cast<size_t>(best)].J, 7));
      };
    DriverHooks hooks;
    hooks.stop = stop;
    if (answers) hooks.answers = answers(ControllerName(problem.controller));
    result.fronts.push_back(
        TraceFront(std::move(problem), study.setup.options, study.pareto, threads, on_eval, {}, hooks));
    if (result.fronts.back().interrupted) {
      result.interrupted = result.fronts.back().interrupted;
      study.problems.clear();
      return result;
    }
  }
  study.problems.clear();
  result.comparison = CompareAtEqualEffort(result.fronts, 7);
  result.json = ParetoJson(result.fronts, result.comparison, study.pareto);
  return result;
}

void CrosscheckFronts(ParetoResult& result, long n) {
  for (size_t f = 0; f < result.fronts.size(); ++f) {
    const ParetoFront& front = result.fronts[f];
    const auto points = front.Front();
    std::optional<OptimizeCrosscheck> check;
    if (NeedsCrosscheck(front.problem, n) && !points.empty()) {
      check.emplace();
      for (const ParetoPoint* p : points) MergeCrosscheck(*check, CrosscheckGains(front.problem, p->x, n, front.threads));
      nlohmann::json j = nlohmann::json::parse(CrosscheckJson(*check).dump());
      j["points"] = points.size();
      result.json["fronts"][f]["crosscheck"] = j;
    }
    result.crosschecks.push_back(check);
  }
}

void WriteParetoOutputs(const ParetoResult& result, const std::string& dir, bool figures, const std::string& gnuplot,
                        ReadmeInputs readme) {
  // front.csv and pareto.json as one set, pareto.json removed first and
  // renamed last; the figures and README.md are drawn from it afterwards.
  FileSet files;
  files.Add(dir + "/front.csv", FrontCsv(result.fronts));
  files.Add(dir + "/pareto.json", result.json.dump(2) + "\n");
  files.Commit();
  if (figures) DrawFronts(result.fronts, dir, gnuplot);
  readme.pareto = result.json;
  readme.figures = figures;
  WriteFileAtomically(dir + "/README.md", OptimisationReadme(readme));
}

}  // namespace tra::optimize
