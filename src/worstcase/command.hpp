// `tra worstcase` below the command line: the searches of every controller,
// the comparison with the worst Monte Carlo sample, the files of the folder,
// and what the terminal says about them.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "base/progress.hpp"
#include "montecarlo/study.hpp"
#include "worstcase/output.hpp"
#include "worstcase/worstcase.hpp"

namespace tra::worstcase {

/// The outcome of one `tra worstcase`.
struct WorstcaseRun {
  WorstcaseOptions options;      ///< with search.threads resolved
  std::vector<Search> searches;  ///< one per controller of mc.controllers
  std::vector<SampleWorst> samples;
  double wall_s = 0;
  std::string out;  ///< the folder written
  /// The signal (SIGINT, SIGTERM) that stopped the search, or 0. An interrupted
  /// run wrote nothing and holds no result.
  int interrupted = 0;

  /// Warnings (evaluations that did not complete), one line each, for stderr.
  std::string Warnings() const;
  /// The terminal's account: per controller its headline, the nominal value
  /// and the worst sample compared; the time; the files written.
  std::string FullReport() const;
};

/// Searches `study`'s box for every controller, compares the result with the
/// worst sample of `compare` (a study folder or runs.csv; read, and refused
/// when bad, before the search) or, when empty, of options.samples samples run
/// here, and writes the folder `out` as one set. Progress goes to `err`.
/// SIGINT or SIGTERM during the search stops it early: the run comes back
/// with `interrupted` set and nothing written.
/// @throws UsageError for a study the search cannot take (no [uncertain]
/// input, a choice input, a box with no usable point).
WorstcaseRun RunWorstcase(const montecarlo::Study& study, WorstcaseOptions options, const std::string& compare,
                          Progress::Mode progress, std::ostream& err, const std::string& out);

}  // namespace tra::worstcase
