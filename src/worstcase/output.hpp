// What `tra worstcase` writes: the search history, the inputs of the largest
// case found for each controller as a study file `tra simulate` replays,
// summary.json (the value, the inputs, the evidence and a headline) and
// report.md, with the worst Monte Carlo sample for comparison.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "worstcase/worstcase.hpp"

namespace tra::worstcase {

/// The worst Monte Carlo sample of one controller (for comparison).
struct SampleWorst {
  bool present = false;
  double value = 0;
  std::uint64_t run = 0;
  std::uint64_t samples = 0;  ///< samples compared (completed runs of the controller)
};

/// The worst sample of each controller in a study folder's runs.csv (or a
/// runs.csv path) of the same study (same inputs and controllers). The folder
/// (of a runs.csv path: its folder) is taken for reading (LockFolderForReading);
/// the file is opened as an InputFile (a regular file within a size bound).
/// @throws UsageError "--compare: ..." if the file cannot be read or does not fit the study.
std::vector<SampleWorst> WorstOfRunsCsv(const montecarlo::Study& study, const WorstcaseOptions& options,
                                        const std::string& path);

/// Runs `samples` samples of the study (its sampling and seed) on `threads` threads; the worst of each controller.
std::vector<SampleWorst> WorstOfSamples(const montecarlo::Study& study, const WorstcaseOptions& options,
                                        std::uint64_t samples, int threads);

/// One sentence of what the search showed, e.g. "largest found 52.31 deg in
/// 3081 evaluations; 5 of 8 polishes agree within 1 %; none of 512
/// space-filling check points is worse".
std::string Headline(const WorstcaseOptions& options, const Search& search);

/// Writes DIR/history.csv, DIR/worst_<controller>.ini, DIR/report.md and
/// DIR/summary.json as one set (FileSet: summary.json last; a failure leaves
/// the earlier set as it was); `source` names where the samples came from ("" for none).
/// @throws std::runtime_error for I/O failures.
void WriteWorstcase(const montecarlo::Study& study, const WorstcaseOptions& options, const Box& box,
                    const std::vector<Search>& searches, const std::vector<SampleWorst>& samples,
                    const std::string& source, double wall_s, int threads, const std::string& dir);

}  // namespace tra::worstcase
