// Replaying one run of a finished (or interrupted) study: the same inputs and
// noise seed, derived again from (mc.seed, i), simulated with every
// controller with the full trajectory, and checked against the run's rows
// in runs.csv.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "montecarlo/study.hpp"

namespace tra::montecarlo {

struct ReplayResult {
  std::string rows;            ///< the replayed runs.csv rows
  std::string recorded_rows;   ///< the rows of the study's runs.csv ("" if it has none)
  std::string recorded_file;   ///< runs.csv or runs.partial.csv that was compared, "" if none
  bool matches = false;        ///< rows == recorded_rows
  std::vector<std::string> controller_dirs;  ///< OUT/<controller>
};

/// Re-simulates run `run` of `study` (read from STUDY_DIR/study.ini) into
/// `out_dir`: for each controller OUT/<controller>/trajectory.csv and
/// summary.json (as `tra simulate` writes them) and OUT/<controller>/study.ini,
/// a study file for `tra simulate` that reproduces the run exactly; and
/// OUT/replay.csv, the runs.csv header and the replayed rows.
/// @throws std::invalid_argument if `run` is out of range or OUT is not writable.
ReplayResult Replay(const Study& study, const std::string& study_dir, std::uint64_t run, const std::string& out_dir);

}  // namespace tra::montecarlo
