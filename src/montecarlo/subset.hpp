// `tra montecarlo` with mc.estimator = subset: the probability that a run
// violates one requirement, P(rho_NAME < 0), by subset simulation
// (requirements/subset_simulation.hpp) for each controller of mc.controllers.
//
// The limit state is g(X) = rho_NAME of the run whose uncertain inputs are X,
// independent standard normals, each mapped through its input's
// distribution: input j takes Quantile_j(Phi(x_j)) (a choice its value at
// Phi(x_j)), so X is distributed as the crude study's inputs and every
// distribution of [uncertain] works, its bounds kept. A run that does not
// complete (or whose parameters are refused) violates the requirement:
// g = -inf. Every run has the sensor noise of the crude study's run 0
// (StudyNoiseSeed(study, 0)): g must be a function of X alone, so the
// probability is over the uncertain inputs with that one noise realisation.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "montecarlo/study.hpp"
#include "requirements/subset_simulation.hpp"
#include "sim/simulator.hpp"

namespace tra::montecarlo {

/// The library's options of mc.subset.* (proposal_std its default, 1).
requirements::SubsetSimulationOptions SubsetOptions(const McOptions& mc);

/// The inputs' values of the standard normal point `x` (one coordinate per
/// input): the texts applied, as SampleParams gives them for a point u of the cube.
std::vector<std::string> SubsetInputs(const Study& study, const std::vector<double>& x);

/// One run of a subset simulation, in the order they were evaluated.
struct SubsetRun {
  int level = 0;                     ///< the level whose samples it drew (0: plain Monte Carlo)
  std::vector<std::string> inputs;   ///< the inputs' values applied
  Status status = Status::kError;
  std::string message;               ///< why it did not complete ("" when ok)
  double rho = 0;                    ///< g: rho_NAME, -inf for a run that did not complete
};

/// The subset simulation of one controller.
struct ControllerSubset {
  ControllerType controller = ControllerType::kPid;
  requirements::SubsetSimulationResult result;
  std::vector<SubsetRun> runs;
};

/// Runs per controller needed for a coefficient of variation of 10 %:
/// crude Monte Carlo (1 - P) / (0.01 P), subset simulation its runs scaled by
/// (cov / 0.1)^2 (the c.o.v. falls as one over the square root of the runs
/// per level). NaN when P = 0.
double CrudeRunsForTenPercent(double p);
double SubsetRunsForTenPercent(const requirements::SubsetSimulationResult& r);

/// The subset simulation of every controller of mc.controllers, in order,
/// each with its own random stream (NormalStream of Derive(Derive(mc.seed,
/// kTagSubset), c) for controller c). The runs of a batch are simulated on
/// `threads` threads into slots, so the result does not depend on them.
std::vector<ControllerSubset> RunSubsetStudy(const Study& study, int threads);

/// runs.csv of a subset simulation: run,controller,level,<inputs...>,status,rho_NAME,message
/// (run counts every evaluation of the study from 0, controller after
/// controller; rho -inf for a run that did not complete).
std::string SubsetRunsCsv(const Study& study, const std::vector<ControllerSubset>& subsets);

/// summary.json of a subset simulation (docs/model.md section 12).
nlohmann::ordered_json SubsetSummaryJson(const Study& study, const std::vector<ControllerSubset>& subsets,
                                         double wall_s, int threads);

/// The terminal headline of each controller: "P(rho_NAME < 0) = P (c.o.v. D, N runs, m levels)",
/// what crude Monte Carlo would need, and when it did not converge, that it did not.
std::string SubsetConsoleText(const Study& study, const std::vector<ControllerSubset>& subsets);

/// report.md of a subset simulation: the estimate and its levels per
/// controller, and whether subset simulation paid (its runs against crude Monte Carlo's).
std::string SubsetReportMarkdown(const Study& study, const std::vector<ControllerSubset>& subsets);

/// The whole study into `dir`: study.ini, runs.csv, summary.json and (if
/// `report`) report.md; returns what the command prints.
/// @throws UsageError for a folder holding an interrupted study, std::runtime_error for I/O failures.
std::string RunSubsetCommand(const Study& study, const std::string& dir, int threads, bool report);

}  // namespace tra::montecarlo
