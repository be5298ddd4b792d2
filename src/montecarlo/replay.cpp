#include "montecarlo/replay.hpp"

#include <filesystem>
#include <memory>

#include "base/errors.hpp"
#include "model/options.hpp"
#include "io/output.hpp"
#include "montecarlo/engine.hpp"
#include "montecarlo/run.hpp"

namespace tra::montecarlo {

ReplayResult Replay(const Study& study, const std::string& study_dir, std::uint64_t run, const std::string& out_dir) {
  if (run >= study.mc.runs)
    throw UsageError("--run " + std::to_string(run) + ": the study has runs 0.." +
                                std::to_string(study.mc.runs - 1));
  EnsureWritableDir(out_dir);
  ReplayResult result;
  const size_t nc = study.mc.controllers.size();
  std::vector<std::unique_ptr<TrajectoryWriter>> writers;
  for (ControllerType c : study.mc.controllers) {
    const std::string dir = out_dir + "/" + ControllerName(c);
    EnsureWritableDir(dir);
    result.controller_dirs.push_back(dir);
    writers.push_back(std::make_unique<TrajectoryWriter>(dir));
  }
  const Sampler sampler = StudySampler(study);
  Simulator simulator;
  const RowTap tap = [&writers](size_t c, const TrajectoryRow& row) { writers[c]->Write(row); };
  std::vector<SimResult> results;
  const RunRecord record = SimulateSample(study, sampler, run, simulator, EnvelopeTimes(study), &tap, &results);
  std::vector<std::string> texts;
  Params sample;
  bool sampled = true;
  try {
    sample = SampleParams(study, sampler, run, texts);
  } catch (const std::invalid_argument&) {
    sampled = false;
  }
  for (size_t c = 0; c < nc; ++c) {
    const std::string& dir = result.controller_dirs[c];
    if (sampled) {
      const Params p = WithController(sample, study.mc.controllers[c]);
      WriteFileAtomically(dir + "/study.ini",
                          "# Run " + std::to_string(run) + " of the Monte Carlo study " + study_dir + "/study.ini, " +
                              ControllerName(study.mc.controllers[c]) + ": `tra simulate THIS_FILE --out DIR` " +
                              "reproduces it exactly.\n" + ToIni(p));
      if (record.outcomes[c].status != Status::kInvalidParameters) {
        WriteFileAtomically(dir + "/summary.json", SummaryJson(p, results[c]).dump(2) + "\n");
      }
    }
    writers[c]->Commit();
  }
  result.rows = RunsCsvRows(study, record);
  WriteFileAtomically(out_dir + "/replay.csv", RunsCsvHeader(study) + result.rows);

  for (const char* name : {kRunsCsv, kRunsPartialCsv}) {
    const std::string path = study_dir + "/" + name;
    if (!std::filesystem::exists(path)) continue;
    result.recorded_file = path;
    ReadRunsCsv(path, study, run + 1, [&](const RunRecord& r) {
      if (r.run == run) result.recorded_rows = RunsCsvRows(study, r);
    });
    break;
  }
  result.matches = !result.recorded_rows.empty() && result.rows == result.recorded_rows;
  return result;
}

}  // namespace tra::montecarlo
