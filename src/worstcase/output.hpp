// What `tra worstcase` writes: the search history, the worst inputs of each
// controller as a study file `tra simulate` replays, summary.json and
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
/// runs.csv path) of the same study (same inputs and controllers).
/// @throws UsageError if the file does not fit the study.
std::vector<SampleWorst> WorstOfRunsCsv(const montecarlo::Study& study, const WorstcaseOptions& options,
                                        const std::string& path);

/// Runs `samples` samples of the study (its sampling and seed) on `threads` threads; the worst of each controller.
std::vector<SampleWorst> WorstOfSamples(const montecarlo::Study& study, const WorstcaseOptions& options,
                                        std::uint64_t samples, int threads);

/// Writes DIR/history.csv, DIR/worst_<controller>.ini, DIR/summary.json and
/// DIR/report.md; `source` names where the samples came from ("" for none).
/// @throws std::runtime_error for I/O failures.
void WriteWorstcase(const montecarlo::Study& study, const WorstcaseOptions& options, const Box& box,
                    const std::vector<Search>& searches, const std::vector<SampleWorst>& samples,
                    const std::string& source, double wall_s, const std::string& dir);

}  // namespace tra::worstcase
