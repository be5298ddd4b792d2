// The cost of a study's requirements in a Monte Carlo run: the runs of a
// study like studies/requirements.ini (Case 1, mass.m uncertain) with its
// [requirements] against the same runs of the same study without them.
#pragma once

#include <string>

#include "bench/measure.hpp"

namespace tra::bench {

struct RequirementsCost {
  int runs = 0;            ///< samples, each simulated with every controller, with and without
  int requirements = 0;    ///< evaluated per run: the study's and kept_control
  Summary plain, with;     ///< thread CPU seconds per sample (both controllers)
  double added = 0;        ///< median over the samples of with / plain - 1
  double target = 0.10;    ///< the added fraction, at most
};

/// quick: a few samples of 1 s runs.
RequirementsCost MeasureRequirementsCost(bool quick, bool verbose);

/// The section (Markdown), with the figure the target is checked on.
std::string RequirementsCostSection(const RequirementsCost& cost);

}  // namespace tra::bench
