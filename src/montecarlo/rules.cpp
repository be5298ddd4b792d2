#include "montecarlo/rules.hpp"

#include <algorithm>
#include <cmath>

#include "base/format.hpp"

namespace tra::montecarlo {

int InputIndex(const Study& study, const std::string& option) {
  for (size_t i = 0; i < study.inputs.size(); ++i)
    if (study.inputs[i].option == option) return static_cast<int>(i);
  return -1;
}

int StrongestInput(const Study& study, const ControllerSummary& controller, int metric) {
  double best = -1;
  int best_i = -1;
  for (size_t i = 0; i < study.inputs.size(); ++i) {
    const double rho = controller.spearman[static_cast<size_t>(metric)].at(study.inputs[i].option);
    if (std::isfinite(rho) && std::fabs(rho) > best) {
      best = std::fabs(rho);
      best_i = static_cast<int>(i);
    }
  }
  return best_i;
}

bool OtherLosesControlMoreOften(const PairSummary& pair) {
  return pair.lost_control.only_other > pair.lost_control.only_baseline;
}

bool LessEffortClaimContradicted(const PairSummary& pair) {
  return pair.metrics[kEffort].fraction_other_better < 0.5;
}

bool NominalFails(const Outcome& nominal, const Requirement& r) {
  return !nominal.ok() || r.Violated(nominal.metrics[static_cast<size_t>(r.metric)]);
}

std::vector<RankedInput> RankByTotalIndex(const SobolMetricSummary& indices) {
  std::vector<RankedInput> ranked;
  for (const auto& [input, total] : indices.total.items) ranked.push_back({input, total, indices.total_interval(input)});
  std::stable_sort(ranked.begin(), ranked.end(), [](const RankedInput& a, const RankedInput& b) {
    const double x = std::isfinite(a.total) ? a.total : -INFINITY, y = std::isfinite(b.total) ? b.total : -INFINITY;
    return x > y;
  });
  for (size_t i = 0; i + 1 < ranked.size(); ++i) ranked[i].above_next = ranked[i].ci95.lo > ranked[i + 1].ci95.hi;
  return ranked;
}

double AuthorityRatio(const Params& p) {
  return p.mass.l_max * p.mass.m * p.plant.g / (p.mass.J_m * p.plant.l * p.actuator.u_max);
}

std::size_t AuthorityBin(double ratio) {
  std::size_t b = 0;
  while (b + 1 < kAuthorityBins && ratio >= kAuthorityEdges[b]) ++b;
  return b;
}

std::string AuthorityBinLabel(std::size_t b) {
  if (b == 0) return "R < " + Sig(kAuthorityEdges[0], 2);
  if (b == kAuthorityBins - 1) return "R >= " + Sig(kAuthorityEdges[kAuthorityBins - 2], 2);
  return Sig(kAuthorityEdges[b - 1], 2) + " <= R < " + Sig(kAuthorityEdges[b], 2);
}

}  // namespace tra::montecarlo
