// The requirements of a study: its `[requirements]` section (NAME = FORMULA,
// or --requirements.NAME=FORMULA), their text in study files, and a run's
// robustness of each one from the run's grid rows (stl.hpp).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/settings.hpp"
#include "model/events.hpp"
#include "requirements/stl.hpp"

namespace tra {
class Simulator;
struct NoiseSample;
struct Params;
struct SimResult;
}  // namespace tra

namespace tra::requirements {

/// Whether `name` may name a requirement: [a-z][a-z0-9_]*.
bool IsRequirementName(const std::string& name);

/// One entry of [requirements].
struct StudyRequirement {
  Formula formula;
  std::string text;                ///< CanonicalText(formula)
  std::string source;              ///< "FILE:LINE" or "--requirements.NAME"
  std::vector<std::string> note;   ///< the comment lines above it in the study file
  const std::string& name() const { return formula.name(); }
};

/// A study's requirements, in file order, then command-line additions.
using StudyRequirements = std::vector<StudyRequirement>;

/// The keys "requirements." + NAME: each value parsed as a formula when it
/// is applied; a later setting of a name replaces the earlier one in place.
class RequirementsGroup : public config::Group {
 public:
  std::vector<std::string> Keys() const override { return {}; }  // open-ended: any NAME
  bool Takes(const std::string& key) const override;
  /// @throws std::invalid_argument "requirements.NAME: at POS: expected WHAT"
  ///         (ParseRequirement) or naming the rule for NAME.
  void Apply(const config::Setting& setting) override;
  const StudyRequirements& requirements() const { return requirements_; }

 private:
  StudyRequirements requirements_;
};

/// The index of the requirement named `name` in `requirements`, for the
/// setting `setting` that names it as it reads in a message
/// ("worstcase.requirement = NAME", "optimize.max_violation.NAME").
/// @throws UsageError "SETTING: the study has no requirement NAME (its
///         requirements: a, b, kept_control)", or "(it has none: ...)" when
///         the study has no [requirements] section.
size_t Find(const StudyRequirements& requirements, const std::string& setting, const std::string& name);

/// The `[requirements]` section of a study file that reads back to the same
/// requirements (canonical formulas, notes as comments), ending in a newline;
/// "" when there are none.
std::string RequirementsIni(const StudyRequirements& requirements);

/// The trajectory columns any of the requirements reads, each once, in the
/// order of the Signal enum.
std::vector<Signal> ColumnsRead(const StudyRequirements& requirements);

/// Collects a run's grid rows, only the columns the requirements read, and
/// gives each requirement's robustness over them. One per thread; Clear()
/// or Reset() before the next run keeps the buffers' memory.
class SignalRecorder {
 public:
  SignalRecorder() = default;
  /// @param requirements must outlive the recorder (or the next Reset).
  explicit SignalRecorder(const StudyRequirements& requirements) { Reset(requirements); }
  /// Clear(), then record for `requirements` (which must outlive that use).
  void Reset(const StudyRequirements& requirements);
  /// A grid row (RowObserver); rows come in increasing time.
  void Add(const TrajectoryRow& row);
  void Clear();
  size_t rows() const { return t_.size(); }
  /// rho of every requirement over the rows added, in the order of the
  /// requirements; NaN for each when no row was added.
  std::vector<double> Robustness();
  /// Robustness() when `run` (whose rows were added) completed; NaN for each
  /// requirement (NotEvaluated) when it did not.
  std::vector<double> Robustness(const SimResult& run);

 private:
  const StudyRequirements* requirements_ = nullptr;
  std::vector<Signal> columns_;
  std::vector<double> t_;
  std::array<std::vector<double>, kColumnCount> values_;
};

/// The robustness of a run that did not complete: NaN for each of `count`
/// requirements.
std::vector<double> NotEvaluated(size_t count);

/// A robustness in JSON: the number when finite, the strings "inf" and
/// "-inf" for a requirement resting on empty windows, null when there is
/// none (NaN: the run did not complete).
nlohmann::json RobustnessJson(double rho);

/// summary.json's "requirements": {NAME: {"formula": canonical text,
/// "robustness": RobustnessJson(rho)}} for every requirement.
/// @pre rho has one value per requirement.
nlohmann::json RequirementsJson(const StudyRequirements& requirements, const std::vector<double>& rho);

/// A robustness for the terminal: 6 significant digits, "inf", "-inf" or "nan".
std::string RobustnessText(double rho);

/// A requirement's verdict for a message: "met" (rho > 0), "violated"
/// (rho < 0), "on the boundary" (rho = 0), "not evaluated" (NaN).
const char* Verdict(double rho);

/// The robustness of every requirement on a run of `params` (validated):
/// simulates it on `simulator` (with the samples of its sensor.noise_file, if
/// it names one) with its grid rows observed, and returns one rho per
/// requirement (NaN for each when the run did not complete). Inside a Monte
/// Carlo study, montecarlo::SimulateParams gives them with the run's metrics.
/// @throws std::invalid_argument for a noise file that cannot be read (ReadRunNoise).
/// @param result if set, receives the run's SimResult.
std::vector<double> RunRobustness(const Params& params, const StudyRequirements& requirements, Simulator& simulator,
                                  SimResult* result = nullptr);

/// RunRobustness with the run's sensor noise given, `noise` (nullptr when
/// params name no sensor.noise_file; else the file's samples, read by the
/// caller, e.g. once for many runs), and its rows recorded by `recorder`,
/// Reset to `requirements` (its buffers kept from run to run); `result`
/// receives the run's SimResult. With no requirements the run is not
/// observed and the answer is empty.
/// @throws std::invalid_argument as Simulator::Run.
std::vector<double> RunRobustness(const Params& params, const StudyRequirements& requirements, Simulator& simulator,
                                  const std::vector<NoiseSample>* noise, SignalRecorder& recorder, SimResult& result);

}  // namespace tra::requirements
