// The stability margins of a gain set, per scenario: the loop linearised by
// tra linearize (docs/model.md 8) at the scenario's operating point (the end of
// its simulation with those gains, nominal plant, the scenario's first noise
// seed), its gain, phase and delay margins and its peak sensitivity. Used as
// constraints (optimize.min_gain_margin_db, optimize.min_phase_margin_deg)
// and reported for the start and the best gains in result.json.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "optimize/problem.hpp"

namespace tra::optimize {

struct DesignMargins {
  bool linearised = false;  ///< false: the loop has no linearisation there (reason says why)
  std::string reason;
  bool stable = false;
  double t_op = 0, phi_op_deg = 0;
  std::optional<double> gain_margin_db;    ///< the upper gain margin; empty: no phase crossover (unbounded)
  std::optional<double> lower_gain_margin_db;  ///< negative: unstable when the loop gain falls by that much; empty: none
  /// The actuator effectiveness range over which the loop is stable
  /// (linear::StableEffectiveness; upper infinite when unbounded); empty when unstable.
  std::optional<double> effectiveness_lower, effectiveness_upper;
  std::optional<double> phase_margin_deg;  ///< the smallest; empty: no gain crossover (unbounded)
  std::optional<double> delay_margin_s;
  double peak_sensitivity = 0;             ///< Ms = max |1 / (1 + L)|
  /// Stable only above an effectiveness > 0: a weaker actuator destabilises it too.
  bool ConditionallyStable() const { return effectiveness_lower && *effectiveness_lower > 0; }
};

/// "GM 12.3 dB, lower GM -15.6 dB, PM 45 deg, DM 0.02 s, Ms 1.4, stable for effectiveness in [0.167, inf)
/// (conditionally stable)": the terminal's text of a gain set's margins.
std::string MarginsText(const DesignMargins& m);

/// The margins of gains x in scenario s (see the header comment).
DesignMargins MarginsOf(const Problem& problem, long scenario, const std::vector<double>& x);

/// One object per scenario ({"scenario", "linearised", "stable", "gain_margin_db", ...}; null: unbounded).
nlohmann::json MarginsJson(const Problem& problem, const std::vector<DesignMargins>& margins);

/// The margins of x in every scenario.
std::vector<DesignMargins> AllMargins(const Problem& problem, const std::vector<double>& x);

}  // namespace tra::optimize
