// What `tra fit` writes: fit.json (the settings, the start, every
// combination and start, and at the optimum the parameters with their
// intervals, the singular values, the covariance and correlation, the
// residuals and the stop reason), the fitted studies, residuals.csv, and the
// terminal table.
#pragma once

#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "fit/run.hpp"
#include "fit/setup.hpp"

namespace tra::fit {

/// The noise each run uses, in words: replayed from its file, or generated
/// from its seed (the data's own noise then counts as measurement error).
std::string NoiseTreatment(const RunModel& run);

/// The statistics of one combination's fit at its optimum.
nlohmann::ordered_json CombinationJson(const Problem& problem, const CombinationFit& fit, const FitOptions& options);

/// fit.json.
nlohmann::ordered_json FitJson(const Setup& setup, const FitFamilies& families, const Problem& problem,
                               const FitOutcome& outcome);

/// The fitted studies: (file name, text). fitted.ini is the data's run (or
/// the first target's); with several runs, fitted_CASE_CONTROLLER.ini for each.
/// `tra simulate FILE` reproduces the fitted run (a noise file is named by its absolute path).
std::vector<std::pair<std::string, std::string>> FittedStudies(const Problem& problem, const FitOutcome& outcome);

/// residuals.csv: what,t,observed,start,fitted,sigma,residual (what: a data column or a target key; t empty for a target).
std::string ResidualsCsv(const Problem& problem, const CombinationFit& fit);

/// The terminal summary: one line per parameter (start, fitted, 95 % interval or why there is none, bounds), the
/// cost, the stop reason, the singular values; with enumeration, one line per combination.
void PrintOutcome(const Problem& problem, const FitOutcome& outcome, std::ostream& out);

}  // namespace tra::fit
