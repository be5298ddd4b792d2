// The report of a finished study: report.md and a self-contained
// report.html (figures embedded as PNG data), drawn by gnuplot from the
// study folder's files (study.ini, runs.csv, summary.json, envelope.csv), so
// that `tra montecarlo --report DIR` can draw it again without re-running.
#pragma once

#include <iosfwd>
#include <string>

#include "montecarlo/study.hpp"

namespace tra::montecarlo {

struct ReportOptions {
  bool figures = true;              ///< false: no figures (gnuplot not needed)
  std::string gnuplot = "gnuplot";  ///< the program, looked up on PATH
};

/// Writes DIR/report.md, DIR/report.html, DIR/figures/*.png and
/// DIR/worst/*.csv (the worst runs, re-simulated, decimated to 10 ms).
/// @throws plot::GnuplotError / GnuplotNotFound if gnuplot fails,
///         std::runtime_error for unreadable study files.
void WriteReport(const Study& study, const std::string& dir, const ReportOptions& options, std::ostream& log);

}  // namespace tra::montecarlo
