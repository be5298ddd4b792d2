#include "io/run_files.hpp"

#include <cstdio>
#include <memory>
#include <stdexcept>

#include "base/files.hpp"
#include "base/format.hpp"
#include "io/output.hpp"
#include "model/params_of.hpp"

namespace tra {

SimResult WriteRunFiles(const Params& params, const std::string& dir, const RowObserver& also,
                        const std::vector<NoiseSample>* noise,
                        const std::function<void(nlohmann::json& summary, const SimResult& result)>& extend) {
  TrajectoryWriter writer(dir);
  const RowObserver write_row = [&](const TrajectoryRow& row) {
    writer.Write(row);
    if (also) also(row);
  };
  Simulator simulator;
  SimResult result;
  nlohmann::json summary_json;
  std::unique_ptr<SensitivityWriter> tangents;
  if (params.sim.sensitivity.empty()) {
    result = simulator.Run(params, write_row, noise);
    summary_json = SummaryJson(params, result);
  } else {
    const std::vector<std::string> options = ParseSensitivityOptions(params.sim.sensitivity, params);
    tangents = std::make_unique<SensitivityWriter>(dir, options);
    Sensitivity sens;
    result = simulator.Differentiate(
        params, options, sens, write_row, [&](double t, const double* d, bool valid) { tangents->Write(t, d, valid); },
        noise);
    summary_json = SummaryJson(params, result);
    AddSensitivityJson(summary_json, sens);
  }
  if (extend) extend(summary_json, result);
  const std::string summary = summary_json.dump(2) + "\n";
  if (!result.ok()) {
    writer.CommitPartial();
    if (tangents) tangents->CommitPartial();
    WriteFileAtomically(dir + "/summary.partial.json", summary);
    return result;
  }
  // summary.json describes trajectory.csv: the old one goes first and the new
  // one comes last, so that no reader ever sees a summary beside a trajectory
  // of another run, whatever stops the process in between.
  AtomicFile summary_file(dir + "/summary.json");
  if (std::fputs(summary.c_str(), summary_file.get()) < 0) throw std::runtime_error("cannot write " + dir + "/summary.json");
  std::remove((dir + "/summary.json").c_str());
  writer.Commit();
  if (tangents) {
    tangents->Commit();
    std::remove((dir + "/sensitivity.partial.csv").c_str());
  }
  summary_file.Commit();
  // A complete run supersedes the leftovers of an earlier failed one.
  std::remove((dir + "/trajectory.partial.csv").c_str());
  std::remove((dir + "/summary.partial.json").c_str());
  return result;
}

std::string MetricsLine(const SimResult& result) {
  const Metrics& m = result.metrics;
  std::string text = "RMSE " + Significant(m.rmse_deg, 5) + " deg (" + Significant(m.rmse_rad, 5) + " rad), effort " +
                     Significant(m.effort, 5) + " rad^2/s^3, TV(u) " + Significant(m.tv_u, 5) + " rad/s^2, max |u| " +
                     Significant(m.max_abs_u, 5) + " rad/s^2, saturated " +
                     Significant(100 * m.saturated_fraction, 3) + " % of the time";
  if (m.overshoot_pct) text += ", overshoot " + Significant(*m.overshoot_pct, 3) + " %";
  if (m.settled) text += *m.settled ? ", settled at " + Significant(*m.settling_time, 4) + " s" : ", not settled";
  const size_t events = result.events.size();
  text += ", " + std::to_string(events) + " mass event" + (events == 1 ? "" : "s");
  return text + "\n";
}

}  // namespace tra
