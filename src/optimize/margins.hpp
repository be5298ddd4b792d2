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
  std::optional<double> phase_margin_deg;  ///< the smallest; empty: no gain crossover (unbounded)
  std::optional<double> delay_margin_s;
  double peak_sensitivity = 0;             ///< Ms = max |1 / (1 + L)|
};

/// The margins of gains x in scenario s (see the header comment).
DesignMargins MarginsOf(const Problem& problem, long scenario, const std::vector<double>& x);

/// One object per scenario ({"scenario", "linearised", "stable", "gain_margin_db", ...}; null: unbounded).
nlohmann::json MarginsJson(const Problem& problem, const std::vector<DesignMargins>& margins);

/// The margins of x in every scenario.
std::vector<DesignMargins> AllMargins(const Problem& problem, const std::vector<double>& x);

}  // namespace tra::optimize
