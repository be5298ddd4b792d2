// What `tra optimize` writes: result.json, history.csv, the best study
// files, the set-up that reproduces J, and the data of the figures.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "optimize/driver.hpp"
#include "optimize/run.hpp"
#include "optimize/setup.hpp"

namespace tra::optimize {

/// `name = value` for each gain: {"k1": 15, ...}.
nlohmann::json GainsJson(const Problem& problem, const std::vector<double>& x);

/// Every sample of an evaluation: scenario, seed, status, message, cost, metrics.
nlohmann::json SamplesJson(const Problem& problem, const Evaluation& e);

/// The per-scenario and set summaries and the constraints of an evaluation.
nlohmann::json EvaluationJson(const Problem& problem, const ObjectiveSpec& spec, const Evaluation& e);

/// A requirement constraint (optimize.max_violation / min_robustness) at the best gains: its value in its own
/// units (RequirementConstraintValue) on the training samples and, after a held-out check, on those.
struct RequirementConstraintCheck {
  const ConstraintSpec* spec = nullptr;
  std::string rule;  ///< "the fraction of samples whose run violates NAME (...) is at most P", ...
  long training_samples = 0;
  double training = 0;
  bool training_holds = false;
  long held_out_samples = 0;  ///< 0: no held-out check
  double held_out = 0;
  bool held_out_holds = false;
};
/// One check per requirement constraint of `spec`, in its order.
/// @param held_out the held-out check of the same best gains, or null.
std::vector<RequirementConstraintCheck> RequirementConstraintChecks(const Problem& problem, const ObjectiveSpec& spec,
                                                                   const Evaluation& best,
                                                                   const ValidationResult* held_out);
/// "min_robustness[calm] (every sample's rho ...): 0.25 on the 8 training samples, holds; ... held-out ...".
std::string RequirementConstraintText(const RequirementConstraintCheck& check);

/// result.json: the set-up, the plan, the start and the best evaluation.
nlohmann::json ResultJson(const Setup& setup, const Problem& problem, const ObjectiveSpec& spec, const DriverPlan& plan,
                          const OptimizationOutcome& outcome);

/// history.csv: one row per objective evaluation (the start is row 0), in
/// order; gains and J printed so they read back exactly.
std::string HistoryCsv(const Problem& problem, const ObjectiveSpec& spec, const std::vector<Evaluation>& history);

/// The file name of scenario s's best study: best_<name>.ini (names are unique within the set).
std::string BestFileName(const Problem& problem, size_t s);
/// The file name of scenario s's resolved study in the set-up: scenarios/<name>.ini.
std::string ScenarioFileName(const Problem& problem, size_t s);

/// A study file `tra simulate` takes: scenario s (its first seed) with gains x,
/// every option written out, with `header` as '#' comment lines on top.
std::string StudyIni(const Problem& problem, size_t s, const std::vector<double>& x, const std::string& header);

/// optimize.ini: the start's [controller] and the resolved [optimize] section
/// with scenarios = scenarios/<name>.ini, so that
/// `tra optimize optimize.ini --out D` repeats the optimisation and
/// `tra optimize optimize.ini --evaluate best.ini` prints the same J.
std::string SetupIni(const Setup& setup, const Problem& problem, const std::string& header);

/// The [controller] section of `params` as INI text.
std::string ControllerIni(const ControllerParams& controller);

/// Decimated plot rows of one run (t, phi_deg, phi_d_deg, e_deg, u_mean, u_min, u_max), one per `every` samples,
/// u's mean/min/max over the commands held until the next row.
/// @throws std::runtime_error if the simulation fails.
std::vector<std::vector<std::string>> TrajectoryPlotRows(const Params& params, const std::vector<NoiseSample>* noise,
                                                         int every = 10);

/// Writes result.json, history.csv, best.ini, best_<scenario>.ini,
/// optimize.ini and scenarios/ as one set (base/files.hpp FileSet): each file
/// under a temporary name first, then renamed into place with result.json,
/// removed first, last; a reader that finds result.json finds its set.
/// @return what was written, for the terminal.
/// @throws std::runtime_error if a file cannot be written or renamed.
std::vector<std::string> WriteResultSet(const Study& study, const OptimizationOutcome& outcome, const std::string& dir);

}  // namespace tra::optimize
