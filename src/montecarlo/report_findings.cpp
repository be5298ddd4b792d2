// The findings of a Monte Carlo report: the answer first, each sentence
// from the typed summary and the rules of rules.hpp.
#include <cmath>

#include "base/format.hpp"
#include "montecarlo/report_parts.hpp"

namespace tra::montecarlo {
namespace {

std::string FailureFinding(const ReportContext& x) {
  const std::vector<Requirement>& fail_if = x.study.mc.fail_if;
  std::string s = "Failure probability";
  if (!fail_if.empty()) {
    s += " (a run fails if it does not complete or ";
    for (size_t r = 0; r < fail_if.size(); ++r)
      s += (r ? (r + 1 == fail_if.size() ? " or " : ", ") : "") + std::string("`") + fail_if[r].text + "`";
    s += ")";
  } else {
    s += " (no requirement set: a run fails only if it does not complete)";
  }
  s += ": ";
  for (size_t c = 0; c < x.nc; ++c) {
    const FailureSummary& f = x.of(c).failure;
    s += (c ? "; " : "") + std::string("**") + x.label(c) + " " + Pct(f.probability) + "** (" + Count(f.failed) +
         " of " + Count(x.of(c).runs) + ", 95 % Wilson interval " + PctInterval(f.wilson95) + ")";
  }
  return s + ".";
}

void RmseFindings(const ReportContext& x, std::vector<std::string>& findings) {
  for (size_t c = 0; c < x.nc; ++c) {
    const MetricSummary& m = x.of(c).metrics_kept_control[kRmseDeg];
    if (m.n == 0) continue;
    findings.push_back(x.label(c) + ", over the " + Count(m.n) + " runs that kept control: RMSE of phi " +
                       Sig(m.mean, 4, "n/a") + " deg on average (95 % bootstrap interval of the mean " +
                       IntervalText(m.ci95_mean) + "), median " + Sig(m.p50, 4, "n/a") + ", 95th percentile " +
                       Sig(m.p95, 4, "n/a") + ", worst " + Sig(m.max->value, 4, "n/a") + " deg (run " +
                       Count(m.max->run) + "); over every completed run the mean is " +
                       Sig(x.of(c).metrics[kRmseDeg].mean, 4, "n/a") + " deg.");
  }
}

void PairedFindings(const ReportContext& x, std::vector<std::string>& findings) {
  for (const PairSummary& pair : x.summary.paired) {
    const PairedMetric& d = pair.metrics[kRmseDeg];
    if (d.n == 0) continue;
    const std::string label = LabelOf(pair.other);
    findings.push_back("Paired on the same samples and noise, `" + pair.difference + "` of the RMSE is " +
                       Sig(d.mean, 4, "n/a") + " deg on average (95 % CI " + IntervalText(d.ci95_mean) + "); the " +
                       label + " has the lower RMSE in **" + Pct(d.fraction_other_better, 4) + "** of the " +
                       Count(d.n) + " samples (95 % Wilson " + PctInterval(d.wilson95_other_better) +
                       "). Effort: mean difference " + Sig(pair.metrics[kEffort].mean, 4, "n/a") +
                       " rad^2/s^3; total variation of u (chattering): " + Sig(pair.metrics[kTvU].mean, 4, "n/a") +
                       " rad/s^2.");
    const PairedMetric& effort = pair.metrics[kEffort];
    findings.push_back("The " + label + " uses less effort than the baseline in only " +
                       Pct(effort.fraction_other_better, 3) + " of the samples (95 % Wilson " +
                       PctInterval(effort.wilson95_other_better) + ") and chatters less in " +
                       Pct(pair.metrics[kTvU].fraction_other_better, 3) +
                       (LessEffortClaimContradicted(pair)
                            ? std::string(": **contrary to the paper's claim, the ") + label +
                                  " does not track better with less control effort** here; it buys its lower RMSE "
                                  "with more effort and much more chattering."
                            : std::string(".")));
  }
}

// Spearman's view of which input goes with the RMSE: with a Sobol study a second view beside the total
// indices (the Sobol finding says why the two may differ), without one the only view, and said to be so.
std::string InfluenceFinding(const ReportContext& x) {
  const auto& inputs = x.study.inputs;
  std::string s = x.included.sobol
                      ? "A second view, by Spearman's rank correlation with the RMSE (monotone association of one "
                        "input alone; why it can rank differently: above), is strongest "
                      : "By Spearman's rank correlation with the RMSE (monotone association of one input alone; "
                        "no Sobol study is included, so interactions and non-monotone effects are not measured), "
                        "the RMSE goes most with ";
  for (size_t c = 0; c < x.nc; ++c) {
    const int best_i = StrongestInput(x.study, x.of(c), kRmseDeg);
    if (best_i < 0) continue;
    const UncertainInput& best = inputs[static_cast<size_t>(best_i)];
    s += std::string(c ? "; " : "") + "for the " + x.label(c) + " with " + InputLabel(best) + " (rho " +
         Sig(x.of(c).spearman[kRmseDeg].at(best.option), 3, "n/a") + ")";
  }
  return s + ".";
}

// The headline ranking: inputs by their total Sobol index of the RMSE, with
// intervals and rank ranges, and whether it holds at twice N.
std::string SobolRankingFinding(const ReportContext& x) {
  const SobolSummary& sobol = *x.included.sobol->sobol;
  std::string s = "**Which input matters**, by the total Sobol index ST of the RMSE (the share of its variance that "
                  "involves the input, interactions included; 95 % bootstrap intervals; " +
                  std::string(x.included.sobol_is_own ? "this study" : "the Sobol study in `sobol/`") +
                  ", N = " + std::to_string(sobol.base_samples) + "): ";
  for (size_t c = 0; c < x.nc; ++c)
    s += std::string(c ? "; " : "") + x.label(c) + " " +
         RankingText(RankByTotalIndex(sobol.of(x.name(c), kRmseDeg)), 4, sobol.base_samples);
  s += ". An input is ranked above another only where their intervals separate (\"rank 1-3\": its order among "
       "the inputs whose intervals overlap its own is not resolved). ";
  if (x.included.sobol_double) {
    const SobolSummary& twice = *x.included.sobol_double->sobol;
    s += "At twice N (N = " + std::to_string(twice.base_samples) + ", *Sobol indices* below): ";
    for (size_t c = 0; c < x.nc; ++c)
      s += std::string(c ? "; " : "") + x.label(c) + " " +
           RankingText(RankByTotalIndex(twice.of(x.name(c), kRmseDeg)), 4, twice.base_samples) + ": the ranking " +
           RankingChangeText(CompareRankings(RankByTotalIndex(sobol.of(x.name(c), kRmseDeg)),
                                             RankByTotalIndex(twice.of(x.name(c), kRmseDeg))));
    s += ". ";
  }
  return s + "Spearman's rho below is a second view: it measures the monotone association of one input alone, "
             "on ranks, where the bulk of the runs counts as much as the tail, while the total index is a share of "
             "the variance, which the largest RMSEs can dominate, and also counts the input's interactions and "
             "non-monotone effects; so the two can rank the inputs differently.";
}

// The largest value the worst-case search found, and how far it moved at the larger budget.
std::string WorstCaseFinding(const ReportContext& x) {
  const WorstcaseSummary &once = *x.included.worstcase, &twice = *x.included.worstcase_double;
  std::string s = "**Worst case found** by `tra worstcase` (the largest `" + once.metric + "`, not a proven maximum): ";
  for (size_t c = 0; c < x.nc; ++c) {
    const WorstcaseController *a = once.find(x.name(c)), *b = twice.find(x.name(c));
    if (!a || !b) continue;
    const WorstChange change = CompareWorst(a->worst, b->worst);
    s += std::string(c ? "; " : "") + x.label(c) + " " + Sig(a->worst, 4, "n/a") + " in " +
         std::to_string(a->evaluations) + " evaluations, " + Sig(b->worst, 4, "n/a") + " in " +
         std::to_string(b->evaluations) + " at the larger budget (moved " + Sig(change.moved, 3, "n/a") + ", " +
         Sig(change.moved_pct, 2, "n/a") + " %: " + (change.holds ? "holds" : "moved") +
         (a->inputs.items == b->inputs.items ? ", at the same inputs" : "") + ")";
  }
  return s + "; budgets " + std::to_string(once.budget) + " and " + std::to_string(twice.budget) +
         " evaluations per controller; \"holds\": within " + Sig(kWorstHoldsPct, 2) + " % (see *Worst case*).";
}

std::string FaultsFinding(const ReportContext& x) {
  std::uint64_t faults = 0;
  for (size_t c = 0; c < x.nc; ++c) faults += x.of(c).faults.count;
  if (faults == 0) return "Every run completed (no integrator failure, no non-finite state, no refused parameters).";
  std::string s = std::to_string(faults) + " runs did not complete; they count as failed and are listed below (";
  bool first = true;
  for (size_t c = 0; c < x.nc; ++c)
    for (const auto& [status, count] : x.of(c).faults.by_status) {
      s += (first ? "" : ", ") + x.label(c) + " " + status + ": " + Count(count);
      first = false;
    }
  return s + ").";
}

std::string LossOfControlFinding(const ReportContext& x) {
  const PassData& pass = x.pass;
  std::string s = "**Loss of control** (a completed run lost control when " + LossOfControlRule(x.study.mc) +
                  ": a sustained departure, not a large transient that recovers; classified before any "
                  "requirement): ";
  for (size_t c = 0; c < x.nc; ++c) {
    const LostControlSummary& l = x.of(c).lost_control;
    s += std::string(c ? "; " : "") + x.label(c) + " " + Pct(l.probability) + " (" + Count(l.count) + " of " +
         Count(l.of_completed) + ", 95 % Wilson " + PctInterval(l.wilson95) + ")";
  }
  for (const PairSummary& pair : x.summary.paired) {
    const PairCounts& l = pair.lost_control;
    s += "; on the same samples both lose control in " + Count(l.both) + ", only the " + LabelOf(pair.baseline) +
         " in " + Count(l.only_baseline) + ", only the " + LabelOf(pair.other) + " in " + Count(l.only_other);
    if (OtherLosesControlMoreOften(pair))
      s += std::string(" (the ") + LabelOf(pair.other) + " loses control more often than the " +
           LabelOf(pair.baseline) + ")";
  }
  s += ". ";
  if (pass.lost_any == 0) return s + "No sample lost control.";
  return s + std::to_string(pass.lost_any_above) + " of the " + std::to_string(pass.lost_any) +
         " samples that lost control have a control-authority ratio R = l_max m g / (J_m l u_max) above 1, "
         "where no controller can hold the roll near level with the mass at the wing tip (nominal R = " +
         Sig(pass.nominal_ratio, 3) + "); see *Control authority*.";
}

}  // namespace

void Findings(const ReportContext& x, Doc& doc) {
  doc.Heading(2, "Findings");
  std::vector<std::string> findings = {LossOfControlFinding(x), FailureFinding(x)};
  RmseFindings(x, findings);
  PairedFindings(x, findings);
  if (x.included.sobol) findings.push_back(SobolRankingFinding(x));
  if (x.included.worstcase && x.included.worstcase_double) findings.push_back(WorstCaseFinding(x));
  if (x.influential >= 0) findings.push_back(InfluenceFinding(x));
  findings.push_back(FaultsFinding(x));
  doc.List(findings);
}

}  // namespace tra::montecarlo
