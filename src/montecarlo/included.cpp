#include "montecarlo/included.hpp"

#include <filesystem>

#include "base/errors.hpp"
#include "base/input_file.hpp"
#include "base/number.hpp"
#include "montecarlo/engine.hpp"
#include "montecarlo/json_number.hpp"

namespace tra::montecarlo {
namespace {

using ojson = nlohmann::ordered_json;

WorstcaseController ReadWorstcaseController(const std::string& name, const ojson& o) {
  WorstcaseController c;
  c.name = name;
  c.nominal = ReadJsonNumber(o.at("nominal"));
  c.worst = ReadJsonNumber(o.at("worst"));
  for (const auto& [input, value] : o.at("inputs").items()) c.inputs.set(input, ReadJsonNumber(value));
  c.evaluations = o.at("evaluations").get<long>();
  const ojson& sample = o.at("worst_sample");
  if (!sample.is_null()) c.worst_sample = Extreme{ReadJsonNumber(sample.at("value")), sample.at("run").get<std::uint64_t>()};
  if (o.contains("headline")) c.headline = o["headline"].get<std::string>();
  return c;
}

// Why the folder `name` (its summary.json carrying `hash`) is not this study's, or "".
std::string Mismatch(const std::string& name, const std::string& hash, const std::string& own) {
  if (own.empty())
    return "`" + name + "/` is not reported: this study's summary.json carries no `study_hash`, so the folder "
           "cannot be told to belong to it (regenerate the study).";
  if (hash.empty())
    return "`" + name + "/` is not reported: its summary.json carries no `study_hash`, so it cannot be told to "
           "belong to this study (study_hash " + own + "); regenerate it from this study.";
  if (hash != own)
    return "`" + name + "/` is not reported: it is the folder of another study (its study_hash " + hash +
           ", this study's " + own + "); regenerate it from this study.";
  return "";
}

std::string Unfinished(const std::string& name, const char* command) {
  return "`" + name + "/` is not reported: it holds no summary.json (`" + command +
         "` into it did not finish); regenerate it from this study.";
}

}  // namespace

const WorstcaseController* WorstcaseSummary::find(const std::string& name) const {
  for (const WorstcaseController& c : controllers)
    if (c.name == name) return &c;
  return nullptr;
}

WorstcaseSummary ReadWorstcaseSummary(const std::string& path) {
  const std::string text = ReadInputFile(path, "summary.json of tra worstcase");
  try {
    const ojson j = ojson::parse(text);
    WorstcaseSummary w;
    if (j.contains("study_hash")) w.study_hash = j["study_hash"].get<std::string>();
    if (j.contains("requirement")) {
      w.requirement = j["requirement"].at("name").get<std::string>();
      return w;
    }
    w.metric = j.at("metric").get<std::string>();
    w.sigma_bound = ReadJsonNumber(j.at("options").at("worstcase").at("sigma_bound"));
    w.wall_s = ReadJsonNumber(j.at("wall_s"));
    if (j.contains("budget")) w.budget = j["budget"].get<long>();
    for (const auto& [name, c] : j.at("controllers").items()) w.controllers.push_back(ReadWorstcaseController(name, c));
    return w;
  } catch (const ojson::exception& e) {
    throw UsageError(path + ": not a summary.json of tra worstcase (" + e.what() + ")");
  }
}

namespace {

// DIR/sobol/double (`name`) beside the Sobol study `sobol` reported.
void ReadSobolDouble(const std::string& folder, const std::string& name, const StudySummary& own, IncludedStudies& in) {
  namespace fs = std::filesystem;
  const std::string path = folder + "/" + kSummaryJson;
  if (!fs::exists(path)) {
    if (fs::is_directory(folder)) in.sobol_double_refused = Unfinished(name, "tra montecarlo");
    return;
  }
  StudySummary twice = ReadSummary(path);
  in.sobol_double_refused = Mismatch(name, twice.study_hash, own.study_hash);
  if (!in.sobol_double_refused.empty()) return;
  const std::uint64_t n = in.sobol->sobol->base_samples;
  if (!twice.sobol || twice.sobol->base_samples != 2 * n) {
    in.sobol_double_refused = "`" + name + "/` is not reported: it is not the Sobol study at twice N = " +
                              std::to_string(n) + " base samples (it has " +
                              (twice.sobol ? std::to_string(twice.sobol->base_samples) + " base samples" : "no Sobol indices") +
                              "); regenerate it with mc.runs = " + std::to_string(2 * in.sobol->sobol->runs_per_controller) +
                              ".";
    return;
  }
  in.sobol_double = std::move(twice);
}

// DIR/worstcase/double beside the worst case reported.
void ReadWorstcaseDouble(const std::string& folder, const std::string& own_hash, IncludedStudies& in) {
  namespace fs = std::filesystem;
  const std::string name = "worstcase/double", path = folder + "/" + kSummaryJson;
  if (!fs::exists(path)) {
    if (fs::is_directory(folder)) in.worstcase_double_refused = Unfinished(name, "tra worstcase");
    return;
  }
  WorstcaseSummary twice = ReadWorstcaseSummary(path);
  in.worstcase_double_refused = Mismatch(name, twice.study_hash, own_hash);
  if (!in.worstcase_double_refused.empty()) return;
  const WorstcaseSummary& once = *in.worstcase;
  if (twice.metric != once.metric || twice.sigma_bound != once.sigma_bound)
    in.worstcase_double_refused = "`" + name + "/` is not reported: it searched another metric or box (" + twice.metric +
                                  ", worstcase.sigma_bound = " + FormatDouble(twice.sigma_bound) + "; `worstcase/`: " +
                                  once.metric + ", " + FormatDouble(once.sigma_bound) + ").";
  else if (!(twice.budget > once.budget) || once.budget <= 0)
    in.worstcase_double_refused = "`" + name + "/` is not reported: its evaluation budget (" +
                                  std::to_string(twice.budget) + " per controller) is not larger than that of `worstcase/` (" +
                                  std::to_string(once.budget) + "), or one of them records none.";
  if (in.worstcase_double_refused.empty()) in.worstcase_double = std::move(twice);
}

}  // namespace

IncludedStudies ReadIncludedStudies(const std::string& dir, const StudySummary& own) {
  namespace fs = std::filesystem;
  IncludedStudies in;
  if (own.sobol) {
    in.sobol = own;
    in.sobol_is_own = true;
  } else if (const std::string path = dir + "/sobol/" + kSummaryJson; fs::exists(path)) {
    StudySummary sobol = ReadSummary(path);
    in.sobol_refused = Mismatch("sobol", sobol.study_hash, own.study_hash);
    if (!sobol.sobol && in.sobol_refused.empty())
      in.sobol_refused = "`sobol/` is not reported: its study has no Sobol indices (mc.sensitivity is not sobol).";
    if (in.sobol_refused.empty()) in.sobol = std::move(sobol);
  } else if (fs::is_directory(dir + "/sobol")) {
    in.sobol_refused = Unfinished("sobol", "tra montecarlo");
  }
  if (in.sobol)
    ReadSobolDouble(in.sobol_is_own ? dir + "/double" : dir + "/sobol/double", in.sobol_is_own ? "double" : "sobol/double",
                    own, in);
  if (const std::string path = dir + "/worstcase/" + kSummaryJson; fs::exists(path)) {
    WorstcaseSummary w = ReadWorstcaseSummary(path);
    in.worstcase_refused = Mismatch("worstcase", w.study_hash, own.study_hash);
    if (in.worstcase_refused.empty() && !w.requirement.empty())
      in.worstcase_refused = "`worstcase/` is not reported: it holds a search of requirement " + w.requirement +
                             "'s least rho (worstcase.requirement), not the worst case of a metric.";
    if (in.worstcase_refused.empty()) in.worstcase = std::move(w);
  } else if (fs::is_directory(dir + "/worstcase")) {
    in.worstcase_refused = Unfinished("worstcase", "tra worstcase");
  }
  if (in.worstcase) ReadWorstcaseDouble(dir + "/worstcase/double", own.study_hash, in);
  return in;
}

}  // namespace tra::montecarlo
