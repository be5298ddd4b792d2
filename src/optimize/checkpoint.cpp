#include "optimize/checkpoint.hpp"

#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "optimize/output.hpp"

namespace tra::optimize {
namespace {

constexpr const char* kHex = "0123456789abcdef";

std::string ToHex(const std::string& bytes) {
  std::string out;
  out.reserve(2 * bytes.size());
  for (unsigned char c : bytes) {
    out += kHex[c >> 4];
    out += kHex[c & 15];
  }
  return out;
}

std::string FromHex(const std::string& hex) {
  auto digit = [](char c) -> int {
    const char* p = std::strchr(kHex, c);
    if (c == 0 || p == nullptr) throw std::invalid_argument("not a hexadecimal digit");
    return static_cast<int>(p - kHex);
  };
  if (hex.size() % 2) throw std::invalid_argument("odd number of hexadecimal digits");
  std::string out;
  for (size_t i = 0; i < hex.size(); i += 2) out += static_cast<char>(digit(hex[i]) * 16 + digit(hex[i + 1]));
  return out;
}

}  // namespace

std::string StudyFingerprint(const Study& study) {
  Setup setup = study.setup;
  setup.options.threads = 0;
  std::string text = SetupIni(setup, study.problem, "");
  for (size_t s = 0; s < study.problem.scenarios.size(); ++s)
    text += StudyIni(study.problem, s, study.problem.start, "");
  return text;
}

namespace {

nlohmann::json EvaluationsJson(const std::vector<Evaluation>& history) {
  nlohmann::json evaluations = nlohmann::json::array();
  for (const Evaluation& e : history) {
    if (e.cached) continue;
    nlohmann::json x = nlohmann::json::array();
    for (std::uint64_t b : GainBits(e.x)) x.push_back(b);
    std::string samples;
    for (const SampleOutcome& o : e.samples) AppendOutcome(samples, o);
    evaluations.push_back({{"index", e.index}, {"x_bits", x}, {"samples", ToHex(samples)}});
  }
  return evaluations;
}

Answers AnswersOf(const nlohmann::json& evaluations) {
  Answers answers;
  for (const auto& e : evaluations) {
    const std::string bytes = FromHex(e.at("samples").get<std::string>());
    std::vector<SampleOutcome> samples;
    for (size_t at = 0; at < bytes.size();) samples.push_back(ReadOutcome(bytes, at));
    answers[e.at("x_bits").get<std::vector<std::uint64_t>>()] = std::move(samples);
  }
  return answers;
}

// DIR/checkpoint.json of `tool` for `fingerprint`, parsed.
nlohmann::json ReadCheckpointJson(const std::string& dir, const std::string& fingerprint, const std::string& tool) {
  const std::string path = dir + "/" + kCheckpointJson;
  if (!std::filesystem::exists(path))
    throw UsageError("--resume: " + path + " does not exist (no interrupted " +
                     (tool == "tra pareto" ? "sweep" : "optimisation") + " in " + dir + ")");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFile(path));
  } catch (const std::exception& e) {
    throw UsageError("--resume: " + path + " is not a checkpoint of " + tool + ": " + e.what());
  }
  if (!j.is_object() || j.value("tool", std::string()) != tool)
    throw UsageError("--resume: " + path + " is not a checkpoint of " + tool);
  if (j.value("study", std::string()) != fingerprint)
    throw UsageError("--resume: the study differs from the one " + path +
                     " was written for (options, scenarios or start gains changed; only optimize.threads may "
                     "change): run it without --resume, or into another --out folder");
  return j;
}

}  // namespace

void WriteCheckpoint(const std::string& dir, const std::string& fingerprint, const std::vector<Evaluation>& history) {
  const nlohmann::json j = {{"tool", "tra optimize"}, {"study", fingerprint}, {"evaluations", EvaluationsJson(history)}};
  WriteFileAtomically(dir + "/" + kCheckpointJson, j.dump(1) + "\n");
}

Answers ReadCheckpoint(const std::string& dir, const std::string& fingerprint) {
  const nlohmann::json j = ReadCheckpointJson(dir, fingerprint, "tra optimize");
  try {
    return AnswersOf(j.at("evaluations"));
  } catch (const std::exception& e) {
    throw UsageError("--resume: " + dir + "/" + kCheckpointJson + " is not a checkpoint of tra optimize: " + e.what());
  }
}

void WriteParetoCheckpoint(const std::string& dir, const std::string& fingerprint,
                           const std::vector<std::pair<std::string, const std::vector<Evaluation>*>>& fronts) {
  nlohmann::json fs = nlohmann::json::array();
  for (const auto& [controller, history] : fronts)
    fs.push_back({{"controller", controller}, {"evaluations", EvaluationsJson(*history)}});
  const nlohmann::json j = {{"tool", "tra pareto"}, {"study", fingerprint}, {"fronts", fs}};
  WriteFileAtomically(dir + "/" + kCheckpointJson, j.dump(1) + "\n");
}

std::map<std::string, Answers> ReadParetoCheckpoint(const std::string& dir, const std::string& fingerprint) {
  const nlohmann::json j = ReadCheckpointJson(dir, fingerprint, "tra pareto");
  std::map<std::string, Answers> out;
  try {
    for (const auto& f : j.at("fronts")) out[f.at("controller").get<std::string>()] = AnswersOf(f.at("evaluations"));
  } catch (const std::exception& e) {
    throw UsageError("--resume: " + dir + "/" + kCheckpointJson + " is not a checkpoint of tra pareto: " + e.what());
  }
  return out;
}

}  // namespace tra::optimize
