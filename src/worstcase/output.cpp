#include "worstcase/output.hpp"

#include <cmath>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/format.hpp"
#include "base/number.hpp"
#include "base/parallel.hpp"
#include "base/text.hpp"
#include "model/options.hpp"
#include "montecarlo/run.hpp"

namespace tra::worstcase {
namespace {

using ojson = nlohmann::ordered_json;

ojson Number(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

void Consider(SampleWorst& w, const montecarlo::Outcome& out, int metric, std::uint64_t run) {
  if (!out.ok()) return;
  const double v = out.metrics[static_cast<size_t>(metric)];
  if (!std::isfinite(v)) return;
  ++w.samples;
  if (!w.present || v > w.value) {
    w.present = true;
    w.value = v;
    w.run = run;
  }
}

std::string StudyFileOf(const montecarlo::Study& study, const Search& search, const std::string& metric) {
  const Params p = ParamsAt(study, search.worst_inputs, search.controller);
  std::string s = "# The worst case of " + metric + " for controller " + ControllerName(search.controller) +
                  " found by tra worstcase (" + metric + " = " + FormatDouble(search.worst_value) + ").\n" +
                  "# tra simulate THIS_FILE --out DIR replays it.\n";
  for (size_t j = 0; j < study.inputs.size(); ++j)
    s += "#   " + study.inputs[j].option + " = " + FormatDouble(search.worst_inputs[j]) + "\n";
  return s + "\n" + ToIni(p);
}

// Inputs on a bound of the box: "mass.m (upper bound)".
std::vector<std::string> OnBounds(const montecarlo::Study& study, const Box& box, const Search& search) {
  std::vector<std::string> on;
  for (size_t j = 0; j < study.inputs.size(); ++j) {
    const double span = box.hi[j] - box.lo[j], v = search.worst_inputs[j];
    if (v <= box.lo[j] + 1e-4 * span) on.push_back("`" + study.inputs[j].option + "` (lower bound)");
    if (v >= box.hi[j] - 1e-4 * span) on.push_back("`" + study.inputs[j].option + "` (upper bound)");
  }
  return on;
}

std::string Report(const montecarlo::Study& study, const WorstcaseOptions& options, const Box& box,
                   const std::vector<Search>& searches, const std::vector<SampleWorst>& samples,
                   const std::string& source) {
  std::string s = "# Worst case of `" + options.metric + "`: " + study.mc.title + "\n\n";
  s += "The largest `" + options.metric + "` over the box of the uncertain inputs (uniform and truncnormal inputs "
       "over their support, normal and lognormal ones within " + FormatDouble(options.sigma_bound) +
       " sigma), found by NLopt's GN_DIRECT_L (" + std::to_string(options.global_evals) +
       " evaluations) then LN_BOBYQA (" + std::to_string(options.local_evals) + ") from the global best, every run "
       "on the study's sensor noise (sensor.seed = " + std::to_string(study.base.sensor.seed) + ").\n\n";
  s += "| input | box | why |\n|---|---|---|\n";
  for (size_t j = 0; j < study.inputs.size(); ++j)
    s += "| `" + study.inputs[j].option + "` | [" + FormatDouble(box.lo[j]) + ", " + FormatDouble(box.hi[j]) + "] | " +
         box.why[j] + " |\n";
  s += "\n| controller | nominal | worst case | worst Monte Carlo sample | evaluations | inputs on a bound |\n"
       "|---|---:|---:|---:|---:|---|\n";
  for (size_t c = 0; c < searches.size(); ++c) {
    const Search& r = searches[c];
    const SampleWorst& w = samples.size() > c ? samples[c] : SampleWorst();
    s += std::string("| ") + ControllerLabel(r.controller) + " | " + Significant(r.nominal_value, 4) + " | " +
         Significant(r.worst_value, 4) + " | " +
         (w.present ? Significant(w.value, 4) + " (run " + std::to_string(w.run) + " of " +
                          std::to_string(w.samples) + ")"
                    : std::string("-")) +
         " | " + std::to_string(r.history.size()) + " | " + Join(OnBounds(study, box, r)) + " |\n";
  }
  s += "\n" + (source.empty() ? std::string("No Monte Carlo samples were compared.")
                              : "Monte Carlo samples from " + source + ".") +
       " The worst inputs of each controller are in `worst_<controller>.ini` (`tra simulate` replays them), every "
       "evaluation in `history.csv`.\n\n| input |";
  for (const Search& r : searches) s += " " + std::string(ControllerLabel(r.controller)) + " worst |";
  s += "\n|---|" + std::string(searches.size() * 5, '-') + "|\n";
  for (size_t j = 0; j < study.inputs.size(); ++j) {
    s += "| `" + study.inputs[j].option + "` |";
    for (const Search& r : searches) s += " " + Significant(r.worst_inputs[j], 5) + " |";
    s += "\n";
  }
  return s;
}

}  // namespace

std::vector<SampleWorst> WorstOfRunsCsv(const montecarlo::Study& study, const WorstcaseOptions& options,
                                        const std::string& path) {
  const std::string file = std::filesystem::is_directory(path) ? path + "/runs.csv" : path;
  std::vector<SampleWorst> worst(study.mc.controllers.size());
  const int metric = montecarlo::FindMetric(options.metric);
  try {
    montecarlo::ReadRunsCsv(file, study, std::numeric_limits<std::uint64_t>::max(), [&](const montecarlo::RunRecord& r) {
      for (size_t c = 0; c < worst.size(); ++c) Consider(worst[c], r.outcomes[c], metric, r.run);
    });
  } catch (const std::runtime_error& e) {
    throw UsageError(std::string("--compare: ") + e.what());
  }
  return worst;
}

std::vector<SampleWorst> WorstOfSamples(const montecarlo::Study& study, const WorstcaseOptions& options,
                                        std::uint64_t samples, int threads) {
  montecarlo::Study mc = study;
  mc.mc.runs = samples;
  mc.mc.sensitivity = montecarlo::Sensitivity::kSpearman;
  const montecarlo::Sampler sampler = montecarlo::StudySampler(mc);
  std::vector<montecarlo::RunRecord> records(samples);
  std::vector<Simulator> simulators(static_cast<size_t>(threads));
  ParallelFor(static_cast<long>(samples), threads, [&](long i, int worker) {
    records[static_cast<size_t>(i)] = montecarlo::SimulateSample(mc, sampler, static_cast<std::uint64_t>(i),
                                                                 simulators[static_cast<size_t>(worker)], {});
  });
  std::vector<SampleWorst> worst(study.mc.controllers.size());
  const int metric = montecarlo::FindMetric(options.metric);
  for (const auto& r : records)
    for (size_t c = 0; c < worst.size(); ++c) Consider(worst[c], r.outcomes[c], metric, r.run);
  return worst;
}

void WriteWorstcase(const montecarlo::Study& study, const WorstcaseOptions& options, const Box& box,
                    const std::vector<Search>& searches, const std::vector<SampleWorst>& samples,
                    const std::string& source, double wall_s, const std::string& dir) {
  EnsureWritableDir(dir);
  WriteFileAtomically(dir + "/history.csv", HistoryCsv(study, options, searches));
  ojson j;
  j["metric"] = options.metric;
  j["study_hash"] = montecarlo::StudyHash(study);  // the Monte Carlo report includes the folder only with its study's hash
  j["options"] = ojson::parse(WorstcaseTable().Json(options).dump());
  j["noise_seed"] = study.base.sensor.seed;
  ojson per;
  for (size_t c = 0; c < searches.size(); ++c) {
    const Search& r = searches[c];
    if (!r.worst_inputs.empty())
      WriteFileAtomically(dir + "/worst_" + ControllerName(r.controller) + ".ini", StudyFileOf(study, r, options.metric));
    ojson o;
    o["nominal"] = Number(r.nominal_value);
    o["worst"] = Number(r.worst_value);
    ojson inputs;
    for (size_t i = 0; i < study.inputs.size() && i < r.worst_inputs.size(); ++i)
      inputs[study.inputs[i].option] = r.worst_inputs[i];
    o["inputs"] = inputs;
    o["evaluations"] = r.history.size();
    o["stop"] = r.stop;
    const SampleWorst& w = samples.size() > c ? samples[c] : SampleWorst();
    o["worst_sample"] = w.present ? ojson{{"value", w.value}, {"run", w.run}, {"samples", w.samples}} : ojson(nullptr);
    per[ControllerName(r.controller)] = o;
  }
  j["controllers"] = per;
  j["samples_from"] = source;
  j["wall_s"] = wall_s;
  WriteFileAtomically(dir + "/summary.json", j.dump(2) + "\n");
  WriteFileAtomically(dir + "/report.md", Report(study, options, box, searches, samples, source));
}

}  // namespace tra::worstcase
