// One run of `tra simulate` and the files it leaves in its folder:
// trajectory.csv, summary.json and, with sim.sensitivity, sensitivity.csv, put
// in place as one set; a failed run leaves *.partial files and touches no
// earlier result.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/params.hpp"
#include "sim/result.hpp"
#include "sim/simulator.hpp"

namespace tra {

/// Runs `params` (validated) into `dir` (made ready by EnsureWritableDir).
/// `also` sees every row as it is written; `noise` is the run's noise file
/// (sensor.noise_file), or null. On success the set trajectory.csv,
/// summary.json (and sensitivity.csv) replaces the folder's earlier one, the
/// summary last, and the leftovers of an earlier failed run are removed; on
/// failure (!result.ok()) the rows computed are in trajectory.partial.csv and
/// summary.partial.json, and the earlier set is untouched. `extend`, if set,
/// adds to the summary (either one) after the run, before it is written.
SimResult WriteRunFiles(const Params& params, const std::string& dir, const RowObserver& also = {},
                        const std::vector<NoiseSample>* noise = nullptr,
                        const std::function<void(nlohmann::json& summary, const SimResult& result)>& extend = {});

/// The metrics of a run with their units, one line ending in a newline.
std::string MetricsLine(const SimResult& result);

}  // namespace tra
