// A fitting problem: the parameters (each driving one or more model
// options, with bounds and a start), the simulations a candidate needs, what
// each is compared with (a data set, metric targets), the weights, and the
// discrete choices fitted one combination at a time.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fit/data.hpp"
#include "model/noise.hpp"
#include "model/params.hpp"

namespace tra::fit {

/// One fitted value: it sets every option of `options` (the first names it).
struct Parameter {
  std::string name;                  ///< the first option: its bounds are fit.lower/upper.NAME
  std::vector<std::string> options;  ///< every option it sets, e.g. mass.mu_k, mass.mu_s
  std::string unit;
  double start = 0, lower = 0, upper = 0;
  double range() const { return upper - lower; }
};

/// One simulation per candidate: the base parameters before the enumeration
/// and the fitted values.
struct RunModel {
  std::string name;  ///< "study", or "CASE.CONTROLLER" for targets
  Params base;
  /// The replayed noise (sensor.noise_file), or null: generated from sensor.seed.
  std::shared_ptr<const std::vector<NoiseSample>> noise;
  bool compare_data = false;  ///< its rows are compared with the data set
};

/// A metric value to match.
struct Target {
  std::string key;     ///< "CASE.CONTROLLER.METRIC" as in fit.target.KEY
  size_t run = 0;      ///< index into Problem::runs
  std::string metric;  ///< one of TargetMetricNames()
  double value = 0;
  double sigma = 1;
  bool sigma_given = false;
};

/// An option fitted at each of a few values in turn.
struct Enumerated {
  std::string option;
  std::vector<std::string> values;
};

/// One combination of enumerated values: (option, value) pairs.
using Assignment = std::vector<std::pair<std::string, std::string>>;

struct Problem {
  std::vector<Parameter> parameters;
  std::vector<RunModel> runs;
  std::optional<DataSet> data;           ///< compared with the run whose compare_data is set
  std::vector<double> column_sigma;      ///< per data column
  std::vector<bool> column_sigma_given;  ///< per data column
  std::vector<Target> targets;
  std::vector<Enumerated> enumerated;
  double peak_after = 2.0;  ///< window start of peak_error_pct [s]

  /// Data values, then targets.
  size_t residual_count() const;
  /// True when every data column and target has a sigma given: the
  /// intervals then use them as they are (chi2 is a test of the fit);
  /// otherwise the residual variance is estimated.
  bool absolute_sigma() const;
  /// Every combination of the enumerated values (one empty one without enumeration), in order.
  std::vector<Assignment> Combinations() const;
  /// The run's parameters for a candidate: base, assignment, then each
  /// parameter's value in every option it drives.
  /// @throws std::invalid_argument (config::InvalidOption) if the result does not validate.
  Params RunParams(size_t run, const Assignment& assignment, const std::vector<double>& x) const;
  std::vector<double> Start() const;
};

/// "mass.friction=coulomb, sim.phi0_deg=-10"; "(none)" when empty.
std::string AssignmentText(const Assignment& assignment);

}  // namespace tra::fit
