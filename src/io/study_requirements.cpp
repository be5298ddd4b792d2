#include "io/study_requirements.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "base/errors.hpp"
#include "base/format.hpp"
#include "base/text.hpp"
#include "io/noise_file.hpp"
#include "sim/simulator.hpp"

namespace tra::requirements {
namespace {

constexpr const char* kPrefix = "requirements.";

// The value of column `column` in a grid row.
double ColumnValue(const TrajectoryRow& row, Signal column) {
  switch (column) {
    case Signal::kPhi: return row.phi;
    case Signal::kPhiDot: return row.phi_dot;
    case Signal::kLm: return row.l_m;
    case Signal::kLmDot: return row.l_m_dot;
    case Signal::kPhiRef: return row.phi_ref;
    case Signal::kPhiMeas: return row.phi_meas;
    case Signal::kUCmd: return row.u_cmd;
    case Signal::kU: return row.u;
    case Signal::kS: return row.s;
    case Signal::kFHat: return row.f_hat;
    case Signal::kFr: return row.f_r;
    default: break;
  }
  throw std::logic_error(std::string("ColumnValue: ") + SignalName(column) + " is not a trajectory column");
}

}  // namespace

bool IsRequirementName(const std::string& name) {
  if (name.empty() || name.front() < 'a' || name.front() > 'z') return false;
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

bool RequirementsGroup::Takes(const std::string& key) const {
  return key.rfind(kPrefix, 0) == 0 && key.size() > std::string(kPrefix).size();
}

void RequirementsGroup::Apply(const config::Setting& setting) {
  const std::string name = setting.key.substr(std::string(kPrefix).size());
  if (!IsRequirementName(name))
    throw std::invalid_argument(setting.key + ": a requirement's name is a lower-case letter followed by lower-case "
                                "letters, digits or '_' ([a-z][a-z0-9_]*), is '" + name + "'");
  Formula formula = ParseRequirement(name, setting.value);
  StudyRequirement parsed{formula, CanonicalText(formula), setting.source, setting.note};
  for (StudyRequirement& old : requirements_) {
    if (old.name() != name) continue;
    parsed.note = old.note;  // a command-line value keeps the file's comment
    old = std::move(parsed);
    return;
  }
  requirements_.push_back(std::move(parsed));
}

std::string RequirementsIni(const StudyRequirements& requirements) {
  if (requirements.empty()) return "";
  std::string text = "[requirements]\n";
  for (const StudyRequirement& r : requirements) {
    if (!r.note.empty()) text += Commented(Join(r.note, "\n"));
    text += r.name() + " = " + r.text + "\n";
  }
  return text;
}

size_t Find(const StudyRequirements& requirements, const std::string& setting, const std::string& name) {
  std::vector<std::string> names;
  for (size_t r = 0; r < requirements.size(); ++r) {
    if (requirements[r].name() == name) return r;
    names.push_back(requirements[r].name());
  }
  throw UsageError(setting + ": the study has no requirement " + name + " (" +
                   (names.empty() ? "it has none: a [requirements] section gives them, NAME = FORMULA"
                                  : "its requirements: " + Join(names)) +
                   ")");
}

std::vector<Signal> ColumnsRead(const StudyRequirements& requirements) {
  std::array<bool, kColumnCount> used{};
  for (const StudyRequirement& r : requirements)
    for (const Node& n : r.formula.nodes())
      if (n.op == Operator::kAtom)
        for (Signal column : ColumnsOf(n.signal)) used[static_cast<size_t>(column)] = true;
  std::vector<Signal> columns;
  for (int k = 0; k < kColumnCount; ++k)
    if (used[static_cast<size_t>(k)]) columns.push_back(static_cast<Signal>(k));
  return columns;
}

void SignalRecorder::Reset(const StudyRequirements& requirements) {
  Clear();
  requirements_ = &requirements;
  columns_ = ColumnsRead(requirements);
}

void SignalRecorder::Add(const TrajectoryRow& row) {
  t_.push_back(row.t);
  for (Signal column : columns_) values_[static_cast<size_t>(column)].push_back(ColumnValue(row, column));
}

void SignalRecorder::Clear() {
  t_.clear();
  for (auto& v : values_) v.clear();
}

std::vector<double> SignalRecorder::Robustness() {
  if (!requirements_) return {};
  const StudyRequirements& reqs = *requirements_;
  std::vector<double> rho(reqs.size(), std::numeric_limits<double>::quiet_NaN());
  if (t_.empty() || reqs.empty()) return rho;
  // The buffers are moved into the signals and back (no copy of the rows), so
  // that the next run reuses their memory, also when a value is refused.
  Signals signals(std::move(t_));
  const auto give_back = [&] {
    t_ = signals.TakeTimes();
    for (Signal column : columns_)
      if (signals.Has(column)) values_[static_cast<size_t>(column)] = signals.Take(column);
  };
  try {
    for (Signal column : columns_) signals.Set(column, std::move(values_[static_cast<size_t>(column)]));
    for (size_t r = 0; r < reqs.size(); ++r) rho[r] = requirements::Robustness(reqs[r].formula, signals);
  } catch (...) {
    give_back();
    throw;
  }
  give_back();
  return rho;
}

std::vector<double> SignalRecorder::Robustness(const SimResult& run) {
  return run.ok() ? Robustness() : NotEvaluated(requirements_ ? requirements_->size() : 0);
}

std::vector<double> NotEvaluated(size_t count) {
  return std::vector<double>(count, std::numeric_limits<double>::quiet_NaN());
}

nlohmann::json RobustnessJson(double rho) {
  if (std::isnan(rho)) return nullptr;
  if (std::isinf(rho)) return rho > 0 ? "inf" : "-inf";
  return rho;
}

nlohmann::json RequirementsJson(const StudyRequirements& requirements, const std::vector<double>& rho) {
  nlohmann::json out = nlohmann::json::object();
  for (size_t r = 0; r < requirements.size(); ++r)
    out[requirements[r].name()] = {{"formula", requirements[r].text}, {"robustness", RobustnessJson(rho.at(r))}};
  return out;
}

std::string RobustnessText(double rho) {
  if (std::isnan(rho)) return "nan";
  if (std::isinf(rho)) return rho > 0 ? "inf" : "-inf";
  return Significant(rho, 6);
}

const char* Verdict(double rho) {
  if (std::isnan(rho)) return "not evaluated";
  return rho > 0 ? "met" : rho < 0 ? "violated" : "on the boundary";
}

std::vector<double> RunRobustness(const Params& params, const StudyRequirements& requirements, Simulator& simulator,
                                  SimResult* result) {
  SignalRecorder recorder;
  const auto noise = ReadRunNoise(params);  // the run's sensor.noise_file, when it names one
  SimResult run;
  std::vector<double> rho = RunRobustness(params, requirements, simulator, noise ? &*noise : nullptr, recorder, run);
  if (result) *result = std::move(run);
  return rho;
}

std::vector<double> RunRobustness(const Params& params, const StudyRequirements& requirements, Simulator& simulator,
                                  const std::vector<NoiseSample>* noise, SignalRecorder& recorder, SimResult& result) {
  recorder.Reset(requirements);
  if (requirements.empty()) {
    result = simulator.Run(params, {}, noise);
    return {};
  }
  result = simulator.Run(params, [&](const TrajectoryRow& row) { recorder.Add(row); }, noise);
  return recorder.Robustness(result);
}

}  // namespace tra::requirements
