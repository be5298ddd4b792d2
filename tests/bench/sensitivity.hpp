// The cost of a run with derivatives (sim.sensitivity) against a plain run in
// the explicit path: Case 1 sampled, AISMC, sim.method=dopri5, metrics only.
#pragma once

#include <string>
#include <vector>

#include "bench/measure.hpp"

namespace tra::bench {

struct SensitivityCost {
  int p = 0;                  ///< options differentiated by
  std::string options;        ///< their names
  Summary plain, with;        ///< seconds per run, the same rounds interleaved
  double ratio = 0;           ///< with.median / plain.median
  double target = 0;          ///< 1 + 0.6 p
};

/// p = 1, 2, 4, 8 (quick: fewer runs, t_end 1 s).
std::vector<SensitivityCost> MeasureSensitivityCost(bool quick, bool verbose);

/// The report's section.
std::string SensitivitySection(const std::vector<SensitivityCost>& costs);

}  // namespace tra::bench
