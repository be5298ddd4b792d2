#include "optimize/pareto_study.hpp"

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/format.hpp"
#include "base/parallel.hpp"
#include "base/progress.hpp"
#include "model/params.hpp"
#include "optimize/figures.hpp"
#include "optimize/output.hpp"

namespace tra::optimize {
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

Histories FrontHistories(const std::vector<ParetoFront>& fronts) {
  Histories runs;
  for (const auto& f : fronts) runs.emplace_back(ControllerName(f.controller), &f.history);
  return runs;
}

ParetoResult RunParetoStudy(ParetoStudy& study, std::ostream& err, StopFn stop, CommandCheckpoint* checkpoint) {
  const int threads = ResolveThreads(static_cast<int>(study.setup.options.threads));
  ParetoResult result;
  for (auto& problem : study.problems) {
    const std::string name = ControllerName(problem.controller);
    Progress progress(err, Progress::Auto(err), "tra pareto " + name, 0, "evaluations");
    // The finished fronts' histories, then this front's (the driver's, as it grows).
    Histories runs = FrontHistories(result.fronts);
    runs.emplace_back(name, nullptr);
    const ProgressFn on_eval = [&progress, &runs, checkpoint](const std::vector<Evaluation>& h, long best) {
      if (progress.enabled())
        progress.Update(h.size(), h.back().phase + ", best J " + Significant(h[static_cast<size_t>(best)].J, 7));
      if (!checkpoint) return;
      runs.back().second = &h;
      checkpoint->Periodic(runs);
    };
    DriverHooks hooks;
    long done = 0;  // the finished fronts' evaluations: `stop` counts those of the sweep
    for (const auto& f : result.fronts) done += static_cast<long>(f.history.size());
    if (stop) hooks.stop = [&stop, done](long evaluations) { return stop(done + evaluations); };
    if (checkpoint) hooks.answers = checkpoint->AnswersOf(name);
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
  if (figures) DrawParetoFigure(result.fronts, dir, gnuplot);
  readme.pareto = result.json.get<ParetoDoc>();
  readme.figures = figures;
  for (const auto& f : result.fronts) readme.answered.push_back(f.answered);
  WriteFileAtomically(dir + "/README.md", OptimisationReadme(readme));
}

}  // namespace tra::optimize
