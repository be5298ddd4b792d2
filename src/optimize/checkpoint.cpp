#include "optimize/checkpoint.hpp"

#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/input_file.hpp"
#include "montecarlo/run.hpp"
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

// The checksum of a checkpoint's content (everything but "checksum"): FNV-1a
// 64 of its serialisation, which parsing and serialising again reproduces.
std::string ContentChecksum(nlohmann::json content) {
  content.erase("checksum");
  const std::string text = content.dump(1);
  return montecarlo::Hex64(montecarlo::Fnv1a(text.data(), text.size()));
}

// What an interrupted run of `tool` is: "optimisation", "sweep".
std::string RunNoun(const std::string& tool) { return tool == "tra pareto" ? "sweep" : "optimisation"; }

}  // namespace

void WriteCheckpoint(const std::string& dir, const std::string& tool, const std::string& fingerprint,
                     const Histories& runs) {
  nlohmann::json rs = nlohmann::json::array();
  for (const auto& [name, history] : runs) rs.push_back({{"name", name}, {"evaluations", EvaluationsJson(*history)}});
  nlohmann::json j = {{"tool", tool}, {"study", fingerprint}, {"runs", rs}};
  j["checksum"] = ContentChecksum(j);
  WriteFileAtomically(dir + "/" + kCheckpointJson, j.dump(1) + "\n");
}

std::map<std::string, Answers> ReadCheckpoint(const std::string& dir, const std::string& tool,
                                              const std::string& fingerprint) {
  const std::string path = dir + "/" + kCheckpointJson;
  if (!std::filesystem::exists(path))
    throw UsageError("--resume: " + path + " does not exist (no interrupted " + RunNoun(tool) + " in " + dir + ")");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadInputFile(path, "checkpoint of " + tool));
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception& e) {
    throw UsageError("--resume: " + path + " is not a checkpoint of " + tool + ": " + e.what());
  }
  if (!j.is_object()) throw UsageError("--resume: " + path + " is not a checkpoint of " + tool);
  if (!j.contains("checksum"))
    throw UsageError("--resume: " + path +
                     " has no checksum (written by an earlier version of tra, or not by tra); nothing was resumed: "
                     "start afresh with --discard-checkpoint in place of --resume");
  if (!j["checksum"].is_string() || j["checksum"].get<std::string>() != ContentChecksum(j))
    throw UsageError("--resume: " + path +
                     " does not match its checksum (damaged or edited since it was written); nothing was resumed: "
                     "start afresh with --discard-checkpoint in place of --resume");
  if (j.value("tool", std::string()) != tool)
    throw UsageError("--resume: " + path + " is not a checkpoint of " + tool);
  if (j.value("study", std::string()) != fingerprint)
    throw UsageError("--resume: the study differs from the one " + path +
                     " was written for (options, scenarios or start gains changed; only optimize.threads may "
                     "change): run it without --resume, or into another --out folder");
  std::map<std::string, Answers> out;
  try {
    for (const auto& r : j.at("runs")) out[r.at("name").get<std::string>()] = AnswersOf(r.at("evaluations"));
  } catch (const std::exception& e) {
    throw UsageError("--resume: " + path + " is not a checkpoint of " + tool + ": " + e.what());
  }
  return out;
}

CommandCheckpoint::CommandCheckpoint(std::string tool, std::string dir, std::string fingerprint, bool resume,
                                     bool discard, bool writes)
    : tool_(std::move(tool)), dir_(std::move(dir)), fingerprint_(std::move(fingerprint)), writes_(writes) {
  if (resume && discard) throw UsageError("--resume and --discard-checkpoint exclude each other");
  if (resume) {
    answers_ = ReadCheckpoint(dir_, tool_, fingerprint_);
    return;
  }
  const std::string path = dir_ + "/" + kCheckpointJson;
  if (!std::filesystem::exists(path)) return;
  if (!discard)
    throw UsageError("--out " + dir_ + " holds the checkpoint " + path + " of an interrupted run: use --resume to "
                     "continue it, or --discard-checkpoint to start afresh");
  if (writes_) std::filesystem::remove(path);
}

const Answers* CommandCheckpoint::AnswersOf(const std::string& name) const {
  const auto it = answers_.find(name);
  return it == answers_.end() ? nullptr : &it->second;
}

std::string CommandCheckpoint::Interrupted(int signal, const Histories& runs) const {
  if (writes_) WriteCheckpoint(dir_, tool_, fingerprint_, runs);
  long evaluations = 0;
  for (const auto& run : runs) evaluations += static_cast<long>(run.second->size());
  const std::string saved = tool_ == "tra pareto"
                                ? std::to_string(evaluations) + " evaluations of " + std::to_string(runs.size()) +
                                      " front(s)"
                                : "evaluations 0.." + std::to_string(evaluations - 1);
  return tool_ + ": interrupted by signal " + std::to_string(signal) + ": " + saved + " saved in " + dir_ + "/" +
         kCheckpointJson + "; continue with the same command and --resume\n";
}

void CommandCheckpoint::Periodic(const Histories& runs) {
  long evaluations = 0;
  for (const auto& run : runs) evaluations += static_cast<long>(run.second->size());
  const auto now = std::chrono::steady_clock::now();
  if (evaluations - saved_evaluations_ < kCheckpointEvaluations &&
      std::chrono::duration<double>(now - saved_time_).count() < kCheckpointSeconds)
    return;
  if (writes_) WriteCheckpoint(dir_, tool_, fingerprint_, runs);
  saved_evaluations_ = evaluations;
  saved_time_ = now;
}

void CommandCheckpoint::Done() const {
  if (writes_) std::filesystem::remove(dir_ + "/" + kCheckpointJson);
}

}  // namespace tra::optimize
