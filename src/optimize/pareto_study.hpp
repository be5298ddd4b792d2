// `tra pareto` as a study: the fronts of every controller of pareto.controllers
// over the [optimize] scenario set, their comparison at equal effort, and
// the files written from them (front.csv, pareto.json, pareto.png/.svg, README.md).
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "optimize/checkpoint.hpp"
#include "optimize/crosscheck.hpp"
#include "optimize/pareto.hpp"
#include "optimize/readme.hpp"
#include "optimize/setup.hpp"

namespace tra::optimize {

struct ParetoStudy {
  Setup setup;
  ParetoOptions pareto;
  std::vector<Problem> problems;  ///< one per pareto.controllers, in that order
};

/// The set-up and one problem per controller (each varying the gains of
/// optimize.params that belong to it, or all its active gains), every rule checked.
/// @throws UsageError naming the option and the rule.
ParetoStudy PrepareParetoStudy(const config::Settings& invocation, const OptimizeOptions& options,
                               const ParetoOptions& pareto, const Params& study,
                               const std::vector<std::string>& default_scenarios);

struct ParetoResult {
  std::vector<ParetoFront> fronts;
  int interrupted = 0;  ///< the signal that stopped the study; then only the fronts' histories are complete
  /// Per front (when optimize.crosscheck applies): every point of the front on
  /// the same training samples against CVODE, the largest differences.
  std::vector<std::optional<OptimizeCrosscheck>> crosschecks;
  bool crosscheck_passed() const {
    for (const auto& c : crosschecks)
      if (c && !c->passed()) return false;
    return true;
  }
  std::vector<EqualEffort> comparison;  ///< at 7 efforts every front covers
  nlohmann::json json;                  ///< pareto.json
};

/// The evaluation histories of the fronts traced so far, by controller name (for a checkpoint).
Histories FrontHistories(const std::vector<ParetoFront>& fronts);

/// Traces every front (progress on `err`: see Progress::Auto), asking `stop`
/// after each evaluation with the evaluations of the sweep so far. With a
/// `checkpoint`, each front's evaluations found in it are answered from it
/// (--resume), and after every evaluation it is offered the histories of the
/// finished fronts and of the front in progress (CommandCheckpoint::Periodic).
/// @throws StartFailure if the study's gains fail.
ParetoResult RunParetoStudy(ParetoStudy& study, std::ostream& err, StopFn stop = {},
                            CommandCheckpoint* checkpoint = nullptr);

/// Every point of each front checked against CVODE on n of its training
/// samples (optimize.crosscheck), into result.crosschecks and pareto.json's
/// fronts[].crosscheck; run by the rank that writes.
void CrosscheckFronts(ParetoResult& result, long n);

/// What makes two sweeps the same: every problem's resolved set-up and scenarios (as StudyFingerprint; not
/// optimize.threads) and the [pareto] options.
std::string ParetoFingerprint(const ParetoStudy& study);

/// Writes front.csv and pareto.json as one set (pareto.json renamed last), then pareto.png/.svg (with
/// `figures`) and README.md into `dir`.
void WriteParetoOutputs(const ParetoResult& result, const std::string& dir, bool figures, const std::string& gnuplot,
                        ReadmeInputs readme);

}  // namespace tra::optimize
