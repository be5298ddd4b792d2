// `tra fit` below its command line: the study built from the loaded
// settings, the output folder taken, every combination fitted from every
// start, and fit.json, the fitted studies, residuals.csv and the figures
// written; the typed result for the terminal's summary.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "fit/run.hpp"
#include "fit/setup.hpp"

namespace tra::fit {

/// How a fit is run and written.
struct FitCommandOptions {
  std::string out_dir;             ///< written into (created if needed, locked for the run)
  bool figures = true;             ///< overlay and residuals, drawn by gnuplot
  std::string gnuplot = "gnuplot"; ///< the program, looked up on PATH
  std::ostream* progress = nullptr;  ///< where the progress of the local fits goes (Progress::Auto), or none
  /// Called once the study is built and the folder taken, before the fits.
  std::function<void(const FitStudy&)> on_start;
};

/// A fit done and written.
struct FitRun {
  FitStudy study;
  FitOutcome outcome;
  std::vector<std::string> written;  ///< the files written into out_dir, in order
};

/// Builds the study from `loaded` (Settings::Load with inputs.Groups()), fits it and writes its files.
/// @throws UsageError for bad input (nothing is written then), SimulationFailure when no start can be
///         simulated, and what writing or gnuplot throws.
FitRun RunFitCommand(const config::Settings& loaded, const FitInputs& inputs, const FitCommandOptions& options);

/// "tra fit: P parameter(s), N residuals, ..." (one line): what is about to be fitted.
std::string FitHeader(const FitStudy& study);

/// The summary of a run: PrintOutcome's table, then the files written.
void PrintFitRun(const FitRun& run, const std::string& out_dir, std::ostream& out);

}  // namespace tra::fit
