#include "montecarlo/included.hpp"

#include <filesystem>

#include "base/errors.hpp"
#include "base/input_file.hpp"
#include "montecarlo/engine.hpp"

namespace tra::montecarlo {
namespace {

using ojson = nlohmann::ordered_json;

double ReadNumber(const ojson& j) { return j.is_null() ? kNaN : j.get<double>(); }

WorstcaseController ReadWorstcaseController(const std::string& name, const ojson& o) {
  WorstcaseController c;
  c.name = name;
  c.nominal = ReadNumber(o.at("nominal"));
  c.worst = ReadNumber(o.at("worst"));
  for (const auto& [input, value] : o.at("inputs").items()) c.inputs.set(input, ReadNumber(value));
  c.evaluations = o.at("evaluations").get<long>();
  const ojson& sample = o.at("worst_sample");
  if (!sample.is_null()) c.worst_sample = Extreme{ReadNumber(sample.at("value")), sample.at("run").get<std::uint64_t>()};
  return c;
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
    w.metric = j.at("metric").get<std::string>();
    w.sigma_bound = ReadNumber(j.at("options").at("worstcase").at("sigma_bound"));
    w.wall_s = ReadNumber(j.at("wall_s"));
    for (const auto& [name, c] : j.at("controllers").items()) w.controllers.push_back(ReadWorstcaseController(name, c));
    return w;
  } catch (const ojson::exception& e) {
    throw UsageError(path + ": not a summary.json of tra worstcase (" + e.what() + ")");
  }
}

IncludedStudies ReadIncludedStudies(const std::string& dir, const StudySummary& own) {
  namespace fs = std::filesystem;
  IncludedStudies in;
  if (own.sobol) {
    in.sobol = own;
    in.sobol_is_own = true;
  } else if (const std::string path = dir + "/sobol/" + kSummaryJson; fs::exists(path)) {
    StudySummary sobol = ReadSummary(path);
    if (sobol.sobol) in.sobol = std::move(sobol);
  }
  if (const std::string path = dir + "/worstcase/" + kSummaryJson; fs::exists(path))
    in.worstcase = ReadWorstcaseSummary(path);
  return in;
}

}  // namespace tra::montecarlo
