#include "fit/command.hpp"

#include <ostream>

#include "base/files.hpp"
#include "base/progress.hpp"
#include "base/stop_signal.hpp"
#include "base/text.hpp"
#include "fit/figures.hpp"
#include "fit/output.hpp"
#include "plot/gnuplot.hpp"

namespace tra::fit {
namespace {

FitOutcome Solve(const Problem& problem, const FitOptions& options, std::ostream* err) {
  if (!err) return RunFit(problem, options);
  Progress progress(*err, Progress::Auto(*err), "tra fit", 0, "local fits");
  FitProgress on_fit;
  if (progress.enabled()) on_fit = [&progress](long done, long) { progress.Update(static_cast<std::uint64_t>(done)); };
  FitOutcome outcome = RunFit(problem, options, on_fit);
  progress.Finish();
  return outcome;
}

std::vector<std::string> WriteOutputs(const FitStudy& study, const FitOutcome& outcome,
                                      const FitCommandOptions& options) {
  const Problem& problem = study.problem;
  const std::string& dir = options.out_dir;
  std::vector<std::string> written;
  WriteFileAtomically(dir + "/fit.json", FitJson(study.setup, study.families, problem, outcome).dump(2) + "\n");
  written.push_back("fit.json");
  for (const auto& [name, text] : FittedStudies(problem, outcome)) {
    WriteFileAtomically(dir + "/" + name, text);
    written.push_back(name);
  }
  WriteFileAtomically(dir + "/residuals.csv", ResidualsCsv(problem, outcome.Best()));
  written.push_back("residuals.csv");
  if (!options.figures) return written;
  FigureInputs in;
  in.problem = &problem;
  in.fit = &outcome.Best();
  if (problem.data) {
    SimulatorPool pool;
    const Evaluator evaluator(problem, outcome.Best().assignment, pool);
    if (outcome.Best().at_start.ok) in.start_rows = evaluator.Trajectory(0, problem.Start());
    in.fitted_rows = evaluator.Trajectory(0, outcome.Best().x());
  }
  for (const plot::FigureSpec& f : FitFigures(in)) {
    plot::DrawFigure(f, dir, options.gnuplot);
    written.push_back(f.stem + ".png/.svg");
  }
  return written;
}

}  // namespace

FitRun RunFitCommand(const config::Settings& loaded, const FitInputs& inputs, const FitCommandOptions& options) {
  FitRun run;
  run.study = BuildStudy(loaded, inputs);
  EnsureWritableDir(options.out_dir);
  if (options.figures) plot::CheckGnuplot(options.gnuplot);
  if (options.on_start) options.on_start(run.study);
  {
    // SIGINT or SIGTERM during the fit ends it with Interrupted, writing nothing.
    const StopSignals signals;
    run.outcome = Solve(run.study.problem, run.study.setup.options, options.progress);
  }
  run.written = WriteOutputs(run.study, run.outcome, options);
  return run;
}

std::string FitHeader(const FitStudy& study) {
  const Problem& problem = study.problem;
  return "tra fit: " + std::to_string(problem.parameters.size()) + " parameter(s), " +
         std::to_string(problem.residual_count()) + " residuals, " + std::to_string(problem.runs.size()) +
         " simulation(s) per evaluation, " + std::to_string(problem.Combinations().size()) + " combination(s) x " +
         std::to_string(study.setup.options.starts) + " start(s), " + study.setup.options.algorithm + "\n";
}

void PrintFitRun(const FitRun& run, const std::string& out_dir, std::ostream& out) {
  PrintOutcome(run.study.problem, run.outcome, out);
  out << "wrote into " << out_dir << ": " << Join(run.written) << "\n";
}

}  // namespace tra::fit
