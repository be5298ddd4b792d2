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

std::vector<RankedInput> RankByInterval(const NamedValues& values,
                                        const std::vector<std::pair<std::string, Interval>>& ci95, double n) {
  std::vector<RankedInput> ranked;
  std::vector<double> lo, hi;
  for (const auto& [input, value] : values.items) {
    Interval ci;
    for (const auto& [name, interval] : ci95)
      if (name == input) ci = interval;
    ranked.push_back({input, value, ci, RankRange{}});
    lo.push_back(ci.lo);
    hi.push_back(ci.hi);
  }
  const std::vector<RankRange> ranks = RankRanges(lo, hi);
  for (size_t i = 0; i < ranked.size(); ++i) ranked[i].rank = ranks[i];
  std::stable_sort(ranked.begin(), ranked.end(), [](const RankedInput& a, const RankedInput& b) {
    const double x = std::isfinite(a.value) ? a.value : -INFINITY, y = std::isfinite(b.value) ? b.value : -INFINITY;
    return x > y;
  });
  for (size_t i = 0; i + 1 < ranked.size(); ++i) {
    const RankedInput &a = ranked[i], &b = ranked[i + 1];
    ranked[i].above_next = a.ci95.lo > b.ci95.hi;
    ranked[i].separating_n = SeparatingSamples(a.value, a.ci95.lo, b.value, b.ci95.hi, n);
  }
  return ranked;
}

std::vector<RankedInput> RankByTotalIndex(const SobolMetricSummary& indices) {
  return RankByInterval(indices.total, indices.total_ci95, static_cast<double>(indices.n));
}

std::vector<RankedInput> RankByFirstOrder(const SobolMetricSummary& indices) {
  return RankByInterval(indices.first, indices.first_ci95, static_cast<double>(indices.n));
}

RankingChange CompareRankings(const std::vector<RankedInput>& at_n, const std::vector<RankedInput>& at_2n) {
  auto find = [](const std::vector<RankedInput>& r, const std::string& input) -> const RankedInput* {
    for (const RankedInput& x : r)
      if (x.input == input && std::isfinite(x.value) && std::isfinite(x.ci95.lo) && std::isfinite(x.ci95.hi))
        return &x;
    return nullptr;
  };
  RankingChange change;
  for (size_t i = 0; i < at_n.size(); ++i)
    for (size_t j = 0; j < at_n.size(); ++j) {
      const RankedInput *a = find(at_n, at_n[i].input), *b = find(at_n, at_n[j].input);
      const RankedInput *a2 = find(at_2n, at_n[i].input), *b2 = find(at_2n, at_n[j].input);
      if (i == j || !a || !b || !a2 || !b2) continue;
      if (a->ci95.lo > b->ci95.hi) {  // a above b at N
        if (a2->value < b2->value) {
          change.holds = false;
          change.reversed.emplace_back(a->input, b->input);
        }
      } else if (b->ci95.lo <= a->ci95.hi && a2->ci95.lo > b2->ci95.hi) {  // tied at N, a above b at 2N
        change.resolved.emplace_back(a->input, b->input);
      }
    }
  return change;
}

std::vector<FirstOrderRemark> FirstOrderRemarks(const SobolMetricSummary& indices) {
  std::vector<FirstOrderRemark> remarks;
  if (indices.first_jansen.items.empty()) return remarks;
  for (const auto& [input, saltelli] : indices.first.items) {
    FirstOrderRemark r{input, saltelli, indices.first_jansen.at(input), indices.first_interval(input),
                       indices.first_jansen_interval(input)};
    r.negative = r.saltelli_ci95.hi < 0 || r.jansen_ci95.hi < 0;
    r.disagree = r.saltelli_ci95.lo > r.jansen_ci95.hi || r.jansen_ci95.lo > r.saltelli_ci95.hi;
    if (r.negative || r.disagree) remarks.push_back(r);
  }
  return remarks;
}

WorstChange CompareWorst(double worst, double worst_at_larger_budget) {
  WorstChange c;
  c.moved = worst_at_larger_budget - worst;
  c.moved_pct = 100 * c.moved / std::fabs(worst);
  c.holds = std::isfinite(c.moved_pct) && std::fabs(c.moved_pct) <= kWorstHoldsPct;
  return c;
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
