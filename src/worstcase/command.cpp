#include "worstcase/command.hpp"

#include <chrono>

#include "base/errors.hpp"
#include "base/format.hpp"
#include "base/parallel.hpp"
#include "base/stop_signal.hpp"
#include "io/study_requirements.hpp"

namespace tra::worstcase {

WorstcaseRun RunWorstcase(const montecarlo::Study& study, WorstcaseOptions options, const std::string& compare,
                          Progress::Mode progress_mode, std::ostream& err, const std::string& out) {
  if (study.inputs.empty()) throw UsageError("the study has no [uncertain] input");
  const bool falsification = FindRequirement(study, options) >= 0;
  const Box box = MakeBox(study, options.sigma_bound);
  options.search.threads = ResolveThreads(options.search.threads);
  WorstcaseRun run;
  run.out = out;
  const auto t0 = std::chrono::steady_clock::now();
  // The compared folder first: bad input is refused before the search.
  std::string source;
  if (!compare.empty()) {
    run.samples = WorstOfRunsCsv(study, options, compare);
    source = "`" + compare + "`";
  }
  // SIGINT or SIGTERM from here on ends the search early and writes nothing
  // (run.interrupted); an earlier result in `out` stays as it is.
  StopSignals signals;
  const long budget = EvaluationBudget(options.search, box.dimensions());
  Progress progress(err, progress_mode, "tra worstcase",
                    static_cast<std::uint64_t>(budget * static_cast<long>(study.mc.controllers.size())),
                    "evaluations");
  long before = 0;
  for (ControllerType controller : study.mc.controllers) {
    const SearchProgress on_eval = [&, controller](long done, Phase phase, double largest) {
      progress.Update(static_cast<std::uint64_t>(before + done),
                      std::string(ControllerName(controller)) + " " + PhaseName(phase) +
                          (falsification ? ", least finite rho " + Significant(-largest, 4)
                                         : ", largest " + Significant(largest, 4)));
    };
    run.searches.push_back(FindWorstCase(study, options, box, controller, on_eval));
    before += budget;
    if ((run.interrupted = StopSignals::Caught())) break;
  }
  progress.Finish();
  if (!run.interrupted && compare.empty() && options.samples > 0) {
    run.samples = WorstOfSamples(study, options, options.samples, options.search.threads);
    source = std::to_string(options.samples) + " samples of the study (mc.sampling, mc.seed) run here";
    run.interrupted = StopSignals::Caught();
  }
  if (run.interrupted) return run;
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  WriteWorstcase(study, options, box, run.searches, run.samples, source, run.wall_s, options.search.threads, out);
  run.options = options;
  return run;
}

std::string WorstcaseRun::Warnings() const {
  std::string text;
  for (const Search& s : searches) {
    const Evidence& e = s.found.evidence;
    if (e.usable < e.evaluations)
      text += "tra worstcase: warning: " + std::string(ControllerName(s.controller)) + ": " +
              std::to_string(e.evaluations - e.usable) + " of " + std::to_string(e.evaluations) +
              " evaluations did not complete (the first: " + s.found.first_refusal + ")\n";
  }
  return text;
}

std::string WorstcaseRun::FullReport() const {
  std::string text;
  long evaluations = 0;
  for (size_t c = 0; c < searches.size(); ++c) {
    const Search& s = searches[c];
    evaluations += s.found.evidence.evaluations;
    const auto shown = [&](double v) {
      return s.falsification ? requirements::RobustnessText(v) : Significant(v, 4);
    };
    text += std::string(ControllerName(s.controller)) + ": " + Headline(options, s) + " (nominal " +
            (s.falsification ? "rho " : "") + shown(s.nominal_value);
    if (c < samples.size() && samples[c].present)
      text += ", worst Monte Carlo sample " + shown(samples[c].value) + " (run " + std::to_string(samples[c].run) + ")";
    text += ")\n";
  }
  const int threads = options.search.threads;
  text += "searched in " + Sig(wall_s, 3) + " s on " + std::to_string(threads) + " thread" +
          (threads == 1 ? "" : "s") + " (" + std::to_string(evaluations) + " evaluations)\n";
  text += "wrote " + out + "/history.csv, summary.json, report.md and worst_<controller>.ini\n";
  return text;
}

}  // namespace tra::worstcase
