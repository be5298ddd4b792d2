// The options of `tra linearize`: the [linearize] section of a study file,
// also `--linearize.key=value` on the command line, each declared once in
// its table (unit, default, rule, help).
#pragma once

#include <optional>

#include "config/option.hpp"
#include "linear/margins.hpp"

namespace tra::linear {

/// `[linearize]`: the operating point and the frequency range of the analysis.
struct LinearizeOptions {
  std::optional<double> t_op;  ///< `linearize.t_op` [s] time of the operating point; none = sim.t_end
  double w_min = 1e-3;         ///< `linearize.w_min` [rad/s] lowest frequency analysed
  double w_max = 1e5;          ///< `linearize.w_max` [rad/s] highest frequency (continuous controller only)
  long points = 20000;         ///< `linearize.points` log-spaced frequencies before refinement

  /// The frequency range of these options.
  FrequencyRange Range() const { return {w_min, w_max, static_cast<int>(points)}; }
  /// @throws config::InvalidOption "linearize.NAME must ..., is VALUE".
  void Validate() const;
};

/// The [linearize] table.
const config::OptionTable<LinearizeOptions>& LinearizeTable();

}  // namespace tra::linear
