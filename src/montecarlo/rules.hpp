// The decisions a Monte Carlo report states in words, as functions of the
// typed results: which input matters most, which controller loses control
// more often, whether the paper's effort claim holds, whether the nominal
// plant meets a requirement, how much control authority a sample has.
#pragma once

#include <cstddef>
#include <string>

#include "model/params.hpp"
#include "montecarlo/run.hpp"
#include "montecarlo/study.hpp"
#include "montecarlo/summary.hpp"

namespace tra::montecarlo {

/// The index of the input named `option` in the study, or -1.
int InputIndex(const Study& study, const std::string& option);

/// The input with the largest |Spearman rho| with `metric` for one
/// controller (inputs without a finite rho skipped; the first on ties), or -1.
int StrongestInput(const Study& study, const ControllerSummary& controller, int metric);

/// Whether the other controller of the pair loses control alone on more
/// samples than the baseline loses it alone (the samples where both or
/// neither lose it say nothing about which is worse).
bool OtherLosesControlMoreOften(const PairSummary& pair);

/// Whether the paired samples contradict the claim that the other controller
/// tracks with less control effort: it uses less effort than the baseline in
/// fewer than half of the samples.
bool LessEffortClaimContradicted(const PairSummary& pair);

/// Whether the nominal run fails requirement `r`: it did not complete, or
/// its value of the metric violates the clause.
bool NominalFails(const Outcome& nominal, const Requirement& r);

/// One input in the ranking of a metric's total Sobol indices.
struct RankedInput {
  std::string input;
  double total = kNaN;
  Interval ci95;
  /// Whether its interval lies wholly above the next input's, so that the
  /// order of the two is resolved (false for the last one).
  bool above_next = false;
};

/// The inputs by total index, largest first (non-finite ones last, file
/// order on ties).
std::vector<RankedInput> RankByTotalIndex(const SobolMetricSummary& indices);

/// The control-authority ratio R = l_max m g / (J_m l u_max): the largest
/// disturbance (the mass at a stop, phi = 0) over the largest control
/// acceleration. Above 1 no controller can hold phi near 0 with the mass at
/// the wing tip.
double AuthorityRatio(const Params& p);

/// The edges of the report's bins of R and their number.
inline constexpr double kAuthorityEdges[] = {0.8, 1.0, 1.2};
inline constexpr std::size_t kAuthorityBins = 4;

/// The bin of R: 0 below 0.8, 1 in [0.8, 1), 2 in [1, 1.2), 3 from 1.2 on.
std::size_t AuthorityBin(double ratio);

/// "R < 0.8", "0.8 <= R < 1", ..., "R >= 1.2".
std::string AuthorityBinLabel(std::size_t bin);

}  // namespace tra::montecarlo
