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

/// What the fit shows before its numbers, in the order of the terminal and
/// fit.json: a MISFIT (with how the intervals are scaled), NOT UNIQUE (with the
/// rival minima), and the parameters that are not identifiable. Empty when none applies.
std::vector<std::string> Findings(const Problem& problem, const FitOutcome& outcome);

/// ", 95 % interval [a, b] (method)" and ": not identifiable (why)", as they apply.
std::string IntervalText(const ParameterStats& stats);

/// The terminal summary: the findings first, one line per parameter (start, fitted, 95 % interval and its method,
/// bounds; why it is not identifiable, why it was profiled), the cost and the scale of the intervals, the singular
/// values, the residual diagnostics per data column, the stop reason, every distinct minimum with its intervals, and
/// with enumeration one line per combination.
void PrintOutcome(const Problem& problem, const FitOutcome& outcome, std::ostream& out);

}  // namespace tra::fit
