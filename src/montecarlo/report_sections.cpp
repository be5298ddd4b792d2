// The sections of tables of a Monte Carlo report, from the typed summary.
#include <algorithm>
#include <cmath>

#include "base/format.hpp"
#include "base/number.hpp"
#include "base/text.hpp"
#include "model/options.hpp"
#include "montecarlo/accumulate.hpp"
#include "montecarlo/report_parts.hpp"

namespace tra::montecarlo {


std::string Pct(double p, int digits) { return std::isfinite(p) ? Sig(100 * p, digits) + " %" : "n/a"; }
std::string IntervalText(const Interval& i, int digits) {
  return "[" + Sig(i.lo, digits, "n/a") + ", " + Sig(i.hi, digits, "n/a") + "]";
}
std::string PctInterval(const Interval& i) { return "[" + Pct(i.lo) + ", " + Pct(i.hi) + "]"; }
std::string LabelOf(const std::string& name) {
  return ControllerLabel(name == "pid" ? ControllerType::kPid : ControllerType::kAismc);
}

namespace {

// Right-aligned columns after a left-aligned first one.
std::string LeftThenRight(size_t columns) { return std::string("l") + std::string(columns - 1, 'r'); }

void FailureTable(const ReportContext& x, Doc& doc) {
  std::vector<std::string> header = {"controller", "runs", "completed", "faults", "failed", "P(fail)", "95 % Wilson"};
  for (const auto& r : x.study.mc.fail_if) header.push_back("`" + r.text + "`");
  std::vector<std::vector<std::string>> rows;
  for (size_t c = 0; c < x.nc; ++c) {
    const ControllerSummary& s = x.of(c);
    const FailureSummary& f = s.failure;
    std::vector<std::string> row = {x.label(c),      Count(s.runs),       Count(s.ok),
                                    Count(s.faults.count), Count(f.failed), Pct(f.probability),
                                    PctInterval(f.wilson95)};
    for (const ClauseSummary& clause : f.clauses) row.push_back(Pct(clause.probability) + " " + PctInterval(clause.wilson95));
    rows.push_back(row);
  }
  doc.Table(header, LeftThenRight(header.size()), rows);
  doc.Paragraph("A clause's column is the fraction of all runs that completed and violate it (a run can violate "
                "several); `failed` counts runs that violate any clause or did not complete.");
}

void PairedFailureTables(const ReportContext& x, Doc& doc) {
  for (const PairSummary& pair : x.summary.paired) {
    const PairCounts& f = pair.failures;
    doc.Table({"paired failures", "count"}, "lr",
              {{"both fail", Count(f.both)},
               {"only " + pair.baseline + " fails", Count(f.only_baseline)},
               {"only " + pair.other + " fails", Count(f.only_other)},
               {"neither fails", Count(f.neither)}});
  }
}

void FaultTable(const ReportContext& x, Doc& doc) {
  std::vector<std::vector<std::string>> faults;
  for (size_t c = 0; c < x.nc; ++c)
    for (const ListedFault& f : x.of(c).faults.first)
      faults.push_back({Count(f.run), x.label(c), "`" + f.status + "`", f.message});
  if (faults.empty()) return;
  doc.Paragraph("Runs that did not complete (the first " + std::to_string(kFaultsListed) +
                " per controller; all are in `runs.csv` with their message):");
  doc.Table({"run", "controller", "status", "message"}, "rlll", faults);
}

// "2.59 (fails)" for the nominal value of a clause's metric.
std::string NominalVerdict(const Outcome& nominal, const Requirement& r) {
  if (!nominal.ok()) return std::string("did not complete (") + StatusName(nominal.status) + ")";
  const double v = nominal.metrics[static_cast<size_t>(r.metric)];
  return Sig(v, 4, "n/a") + (NominalFails(nominal, r) ? " **(fails)**" : " (meets)");
}

void NominalTable(const ReportContext& x, Doc& doc) {
  const auto& fail_if = x.study.mc.fail_if;
  std::vector<std::string> header = {"requirement"};
  for (size_t c = 0; c < x.nc; ++c) {
    header.push_back(x.label(c) + " nominal");
    header.push_back(x.label(c) + " P(fail) [95 % Wilson]");
  }
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> failing;
  for (size_t r = 0; r < fail_if.size(); ++r) {
    std::vector<std::string> row = {"`" + fail_if[r].text + "`"};
    for (size_t c = 0; c < x.nc; ++c) {
      row.push_back(NominalVerdict(x.nominal[c], fail_if[r]));
      const ClauseSummary& clause = x.of(c).failure.clauses[r];
      row.push_back(Pct(clause.probability) + " " + PctInterval(clause.wilson95));
      if (NominalFails(x.nominal[c], fail_if[r]))
        failing.push_back("the nominal " + x.label(c) + " already fails `" + fail_if[r].text + "`");
    }
    rows.push_back(row);
  }
  if (rows.empty()) return;
  doc.Paragraph("Each requirement at the nominal plant (every input at its nominal value, the study's own sensor "
                "seed) and over the uncertainty set (a clause's probability is over all runs; faults are counted "
                "in `failed` below):");
  doc.Table(header, LeftThenRight(header.size()), rows);
  doc.Paragraph(failing.empty() ? "The nominal plant meets every requirement with every controller."
                                : "Note: " + Join(failing, "; ") +
                                      ", so that requirement's failure probability measures the threshold, not the "
                                      "robustness; the exceedance curves below show every threshold.");
}

// A number of a wide table: Sig, but below 1e-3 in magnitude in exponent
// form with as many significant digits (9.901e-10, not 0.0000000009901), so
// that a column is not as wide as the zeros of its smallest value.
std::string Narrow(double v, int digits) {
  return std::isfinite(v) && v != 0 && std::fabs(v) < 1e-3 ? Scientific(v, digits - 1) : Sig(v, digits, "n/a");
}
// "[lo, hi]" of a wide table, each through Narrow.
std::string NarrowInterval(const Interval& i, int digits = 4) {
  return "[" + Narrow(i.lo, digits) + ", " + Narrow(i.hi, digits) + "]";
}

// "VALUE (RUN)" of a min or max.
std::string ValueAndRun(const std::optional<Extreme>& extreme) {
  return extreme ? Narrow(extreme->value, 4) + " (" + Count(extreme->run) + ")" : "n/a (0)";
}

// One controller's metric table.
void MetricTable(const std::array<MetricSummary, kMetricCount>& metrics, Doc& doc) {
  std::vector<std::vector<std::string>> rows;
  for (int m = 0; m < kMetricCount; ++m) {
    const MetricSummary& s = metrics[static_cast<size_t>(m)];
    if (s.n == 0) continue;
    rows.push_back({"`" + std::string(MetricName(m)) + "`", MetricUnit(m), Count(s.n), Narrow(s.mean, 4),
                    NarrowInterval(s.ci95_mean), Narrow(s.std, 3), Narrow(s.p5, 4), Narrow(s.p50, 4),
                    Narrow(s.p95, 4), Narrow(s.p99, 4), ValueAndRun(s.min), ValueAndRun(s.max)});
  }
  doc.Table({"metric", "unit", "n", "mean", "95 % CI", "std", "p5", "p50", "p95", "p99", "min (run)", "max (run)"},
            "llrrrrrrrrrr", rows);
  // A settling time exists only for a run that settled (docs/model.md section 6): say over which runs.
  const std::uint64_t runs = metrics[kRmseDeg].n, settled = metrics[kSettlingTime].n;
  if (settled > 0 && settled < runs)
    doc.Paragraph("`settling_time` is over the " + Count(settled) + " of these " + Count(runs) +
                  " runs that settled; the other " + Count(runs - settled) +
                  " never entered the band to stay before the end of the run and have no settling time.");
}

// The metrics whose Sobol indices the report shows.
constexpr int kSobolShown[] = {kRmseDeg, kMaxAbsEDeg, kEffort};

}  // namespace

std::string IndexWithInterval(double value, const Interval& interval) {
  return Sig(value, 3, "n/a") + " " + IntervalText(interval, 3);
}

namespace {

std::string RankRangeText(const RankRange& r) {
  if (r.lo == 0) return "no rank";
  return r.lo == r.hi ? "rank " + std::to_string(r.lo) : "rank " + std::to_string(r.lo) + "-" + std::to_string(r.hi);
}

// N rounded up to two significant digits, "2600".
std::string RoundedUp(double n) {
  if (!(n >= 10)) return Sig(std::ceil(n), 2);
  const double unit = std::pow(10.0, std::floor(std::log10(n)) - 1);
  return FormatDouble(std::ceil(n / unit) * unit);
}

std::string PairText(const std::pair<std::string, std::string>& p) { return "`" + p.first + "` over `" + p.second + "`"; }

std::string PairsText(const std::vector<std::pair<std::string, std::string>>& pairs) {
  std::string s;
  for (size_t i = 0; i < pairs.size(); ++i) s += (i ? ", " : "") + PairText(pairs[i]);
  return s;
}

}  // namespace

std::string RankingText(const std::vector<RankedInput>& ranked, size_t shown, std::uint64_t n) {
  shown = std::min(shown, ranked.size());
  std::string s, ties;
  for (size_t i = 0; i < shown; ++i) {
    s += (i ? ", " : "") + ("`" + ranked[i].input + "` ") + IndexWithInterval(ranked[i].value, ranked[i].ci95) + " (" +
         RankRangeText(ranked[i].rank) + ")";
    if (i + 1 >= shown || ranked[i].above_next || !std::isfinite(ranked[i + 1].value)) continue;
    const double at = ranked[i].separating_n;
    ties += std::string(ties.empty() ? "" : ", ") + "`" + ranked[i].input + "`/`" + ranked[i + 1].input + "` " +
            (std::isfinite(at) ? "N = " + RoundedUp(at) : std::string("no N (equal estimates)"));
  }
  if (!ties.empty())
    s += "; not separated at N = " + std::to_string(n) +
         ", the N at which neighbours would separate if their interval widths shrink as 1/sqrt(N): " + ties;
  return s;
}

std::string RankingChangeText(const RankingChange& change) {
  std::string s = change.holds ? "holds at twice N (no order resolved at N is reversed at 2N)"
                               : "moved at twice N: the order resolved at N of " + PairsText(change.reversed) +
                                     " is reversed at 2N";
  if (!change.resolved.empty()) s += "; resolved at 2N only: " + PairsText(change.resolved);
  return s;
}

namespace {

// What a requirement's runs showed, with its evidence.
std::string RequirementHeadline(const RequirementSummary& r) {
  if (r.violations == 0)
    return "no violation in " + Count(r.runs) + " runs: p < " + Pct(r.p_violation_ci.hi) + " (95 %)";
  std::string s = "violated by " + Count(r.violations) + " of " + Count(r.runs) + " runs, p = " + Pct(r.p_violation) +
                  " (95 % Wilson " + PctInterval(r.p_violation_ci) + ")";
  const std::uint64_t faults = r.runs - r.completed;
  if (faults > 0) s += ", of them " + Count(faults) + " that did not complete";
  return s;
}

}  // namespace

void RequirementsSection(const ReportContext& x, Doc& doc) {
  if (x.study.requirements.empty()) return;
  doc.Heading(2, "Requirements");
  doc.Paragraph(
      "The study's `[requirements]`, formulas of signal temporal logic over each run's grid rows (docs/model.md "
      "section 12), in canonical form. A run's robustness rho is > 0 when it meets the formula and < 0 when it "
      "violates it, by how much in the units of the signals the formula compares. p is the probability that a run "
      "violates it, P(rho < 0), over every run: a run that did not complete counts as a violation (a requirement "
      "that cannot be checked is not met). With no violation, the upper end of the 95 % Wilson interval bounds p; "
      "it is not an estimate of p. p5, p50, p95: quantiles of the finite rho of the completed runs (DDSketch, "
      "relative accuracy 0.001); infinite: completed runs whose rho rests on empty windows, left out of them. `" +
      std::string(kKeptControl) + "` is the loss-of-control rule written as a formula (mc.loss_window, "
      "mc.loss_band_deg): violated exactly where `lost_control` is 1, its p over every run where the loss of "
      "control above is over the completed runs.");
  std::vector<std::vector<std::string>> rows;
  for (size_t r = 0; r < x.study.requirements.size(); ++r) {
    const std::string& name = x.study.requirements[r].name();
    std::vector<std::string> headlines;
    std::string formula;
    for (size_t c = 0; c < x.nc; ++c) {
      const std::vector<RequirementSummary>& all = x.of(c).requirements;
      const auto it = std::find_if(all.begin(), all.end(), [&](const RequirementSummary& s) { return s.name == name; });
      if (it == all.end()) continue;
      formula = it->formula;
      headlines.push_back("**" + x.label(c) + "**: " + RequirementHeadline(*it) + ".");
      rows.push_back({"`" + name + "`", x.label(c), Count(it->violations) + " / " + Count(it->runs),
                      Pct(it->p_violation), PctInterval(it->p_violation_ci), Narrow(it->p5, 4), Narrow(it->p50, 4),
                      Narrow(it->p95, 4), Count(it->infinite)});
    }
    if (headlines.empty()) continue;
    doc.Paragraph("`" + name + " = " + formula + "`: " + Join(headlines, " "));
  }
  doc.Table({"requirement", "controller", "violations / runs", "p", "95 % Wilson", "rho p5", "rho p50", "rho p95",
             "infinite"},
            "llrrrrrrr", rows);
}

void Failures(const ReportContext& x, Doc& doc) {
  doc.Heading(2, "Requirements and failures");
  NominalTable(x, doc);
  FailureTable(x, doc);
  PairedFailureTables(x, doc);
  FaultTable(x, doc);
}

void MetricsSection(const ReportContext& x, Doc& doc) {
  doc.Heading(2, "Metrics");
  doc.Paragraph("First over the completed runs that kept control, then over every completed run (a run that lost "
                "control has a meaningless overshoot or settling time: it describes the fall, not the controller). "
                "CI: 95 % percentile interval of the mean from " + std::to_string(x.study.mc.bootstrap) +
                " Poisson-bootstrap replicates (fixed seed), which stays within the support of these non-negative "
                "metrics; p5 ... p99: quantiles within 0.1 % relative error (DDSketch); min and max with the run "
                "that gave them.");
  for (size_t c = 0; c < x.nc; ++c) {
    doc.Heading(3, x.label(c) + ", runs that kept control");
    MetricTable(x.of(c).metrics_kept_control, doc);
    doc.Heading(3, x.label(c) + ", every completed run");
    MetricTable(x.of(c).metrics, doc);
  }
}

void PairedDifferences(const ReportContext& x, Doc& doc) {
  for (const PairSummary& pair : x.summary.paired) {
    const std::string& other = pair.other;
    doc.Heading(2, "Paired differences `" + pair.difference + "`");
    doc.Paragraph("On the samples where both completed, with the same parameters and the same noise (common random "
                  "numbers): the difference d per sample, its mean with a 95 % CI, quantiles, and the fraction of "
                  "samples where the " + other + " is better (d < 0; lower is better for every metric) with its Wilson interval.");
    std::vector<std::vector<std::string>> rows;
    for (int m = 0; m < kMetricCount; ++m) {
      const PairedMetric& d = pair.metrics[static_cast<size_t>(m)];
      if (d.n == 0) continue;
      rows.push_back({"`" + std::string(MetricName(m)) + "`", Count(d.n), Sig(d.mean, 4, "n/a"),
                      IntervalText(d.ci95_mean), Sig(d.p5, 4, "n/a"), Sig(d.p50, 4, "n/a"), Sig(d.p95, 4, "n/a"),
                      Pct(d.fraction_other_better, 4), PctInterval(d.wilson95_other_better), Pct(d.fraction_tied, 3)});
    }
    doc.Table({"metric", "n", "mean d", "95 % CI", "p5", "p50", "p95", other + " better", "95 % Wilson", "tied"},
              "lrrrrrrrrr", rows);
  }
}

void Spearman(const ReportContext& x, Doc& doc) {
  const Study& study = x.study;
  if (study.inputs.empty()) return;
  doc.Heading(2, "Which input matters: Spearman rank correlation");
  doc.Paragraph("Spearman's rho of each uncertain input with the metrics, over the completed runs of each "
                "controller (every metric is in `summary.json`). |rho| above about " +
                Sig(2.0 / std::sqrt(static_cast<double>(std::max<std::uint64_t>(2, study.mc.runs))), 2, "n/a") +
                " (2 / sqrt(n)) is unlikely to be chance.");
  // One table per controller: side by side, the columns of two controllers
  // would not fit a page's width.
  const int shown[] = {kRmseDeg, kMaxAbsEDeg, kEffort, kTvU, kSaturatedFraction};
  std::vector<std::string> header = {"input"};
  for (int m : shown) header.push_back("`" + std::string(MetricName(m)) + "`");
  for (size_t c = 0; c < x.nc; ++c) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& input : study.inputs) {
      std::vector<std::string> row = {"`" + input.option + "`"};
      for (int m : shown) row.push_back(Sig(x.of(c).spearman[static_cast<size_t>(m)].at(input.option), 2, "n/a"));
      rows.push_back(row);
    }
    doc.Heading(3, x.label(c) + ": Spearman's rho of each input with the metrics");
    doc.Table(header, LeftThenRight(header.size()), rows);
  }
}

namespace {

// The first-order ranking of the RMSE, tied where the intervals overlap.
void FirstOrderRanking(const ReportContext& x, const SobolSummary& sobol, Doc& doc) {
  std::vector<std::string> items;
  for (size_t c = 0; c < x.nc; ++c)
    items.push_back(x.label(c) + ": " +
                    RankingText(RankByFirstOrder(sobol.of(x.name(c), kRmseDeg)), x.study.inputs.size(), sobol.base_samples) +
                    ".");
  doc.Paragraph("First-order indices S of `rmse_deg` by size (Saltelli 2010's estimate). One input is ranked above "
                "another only where their 95 % intervals separate; \"rank 2-5\" means that its interval overlaps "
                "those of inputs that could take any of ranks 2 to 5, so their order is not resolved:");
  doc.List(items);
}

// Where the two first-order estimators call for a remark (`at`: "" for the
// Sobol study reported, " at 2N" for its double).
void FirstOrderChecks(const ReportContext& x, const SobolSummary& sobol, Doc& doc, const std::string& at = "") {
  std::vector<std::string> items;
  bool any_jansen = false;
  for (size_t c = 0; c < x.nc; ++c)
    for (int m : kSobolShown) {
      const SobolMetricSummary& ix = sobol.of(x.name(c), m);
      any_jansen = any_jansen || !ix.first_jansen.items.empty();
      for (const FirstOrderRemark& r : FirstOrderRemarks(ix)) {
        std::string s = x.label(c) + " `" + MetricName(m) + "`, `" + r.input + "`: Saltelli S = " +
                        IndexWithInterval(r.saltelli, r.saltelli_ci95) + ", Jansen S = " +
                        IndexWithInterval(r.jansen, r.jansen_ci95) + ". ";
        if (r.negative)
          s += "An interval lies wholly below 0, where no index can be, so it does not cover the true index: at N = " +
               std::to_string(sobol.base_samples) + " the bootstrap interval understates that estimator's error "
               "for this input. ";
        if (r.disagree) s += "The two estimators disagree beyond their intervals. ";
        items.push_back(s + "This first-order index is not resolved at this N.");
      }
    }
  if (!any_jansen) {
    doc.Paragraph("This Sobol study's summary.json holds no second (Jansen) first-order estimate: regenerate it to "
                  "check the first-order indices.");
    return;
  }
  if (items.empty()) {
    doc.Paragraph("First-order check" + at + " (N = " + std::to_string(sobol.base_samples) +
                  "): no interval lies wholly below 0 and the two estimators' intervals overlap for every input of "
                  "the metrics above.");
    return;
  }
  doc.Paragraph("First-order check" + at + " (N = " + std::to_string(sobol.base_samples) +
                "): the indices where an interval lies wholly below 0 or the two estimators' intervals do not "
                "overlap:");
  doc.List(items);
}

// The median over inputs and controllers of the width of ST's interval of the RMSE at N over that at 2N.
double MedianNarrowing(const ReportContext& x, const SobolSummary& at_n, const SobolSummary& at_2n) {
  std::vector<double> ratios;
  for (size_t c = 0; c < x.nc; ++c)
    for (const auto& input : x.study.inputs) {
      const Interval a = at_n.of(x.name(c), kRmseDeg).total_interval(input.option);
      const Interval b = at_2n.of(x.name(c), kRmseDeg).total_interval(input.option);
      const double r = (a.hi - a.lo) / (b.hi - b.lo);
      if (std::isfinite(r)) ratios.push_back(r);
    }
  if (ratios.empty()) return kNaN;
  std::sort(ratios.begin(), ratios.end());
  const size_t m = ratios.size() / 2;
  return ratios.size() % 2 ? ratios[m] : 0.5 * (ratios[m - 1] + ratios[m]);
}

// The total indices of the RMSE at N and at 2N (DIR/sobol/double).
void SobolAtTwiceN(const ReportContext& x, const SobolSummary& sobol, Doc& doc) {
  if (!x.included.sobol_double) {
    if (!x.included.sobol_double_refused.empty()) doc.Paragraph(x.included.sobol_double_refused);
    return;
  }
  const StudySummary& twice = *x.included.sobol_double;
  const SobolSummary& s2 = *twice.sobol;
  const std::string n = std::to_string(sobol.base_samples), n2 = std::to_string(s2.base_samples);
  const std::string folder = x.included.sobol_is_own ? "double/" : "sobol/double/";
  const PerformanceSummary perf = twice.performance.value_or(PerformanceSummary());
  doc.Paragraph("At twice N: the same study with N = " + n2 + " base samples in `" + folder + "` (its study_hash is this "
                "study's; " + std::to_string(s2.runs_per_controller) + " runs per controller, " +
                Sig(perf.wall_s, 3, "n/a") + " s wall on " + std::to_string(perf.threads_per_rank) + " thread(s) x " +
                std::to_string(perf.ranks) + " rank(s)). With the same mc.seed its first N base rows are those of "
                "N = " + n + " (the same Sobol points), so the two estimates share half their runs: this checks "
                "whether twice the samples keep the order, it is not an independent replication. Total indices ST "
                "of `rmse_deg` and their rank ranges at N and 2N:");
  std::vector<std::string> header = {"input"};
  for (size_t c = 0; c < x.nc; ++c)
    for (const char* what : {" ST at N = ", " ST at 2N = "})
      header.push_back(x.label(c) + what + (std::string(what).find("2N") != std::string::npos ? n2 : n));
  std::vector<std::vector<std::string>> rows;
  for (const auto& input : x.study.inputs) rows.push_back({InputLabel(input)});
  std::vector<std::string> verdicts;
  for (size_t c = 0; c < x.nc; ++c) {
    const std::vector<RankedInput> at_n = RankByTotalIndex(sobol.of(x.name(c), kRmseDeg));
    const std::vector<RankedInput> at_2n = RankByTotalIndex(s2.of(x.name(c), kRmseDeg));
    for (size_t i = 0; i < x.study.inputs.size(); ++i)
      for (const auto* ranking : {&at_n, &at_2n})
        for (const RankedInput& r : *ranking)
          if (r.input == x.study.inputs[i].option)
            rows[i].push_back(IndexWithInterval(r.value, r.ci95) + " (" + RankRangeText(r.rank) + ")");
    verdicts.push_back(x.label(c) + ": the total-index ranking " + RankingChangeText(CompareRankings(at_n, at_2n)) +
                       "; the first-order ranking " +
                       RankingChangeText(CompareRankings(RankByFirstOrder(sobol.of(x.name(c), kRmseDeg)),
                                                         RankByFirstOrder(s2.of(x.name(c), kRmseDeg)))) +
                       ".");
  }
  doc.Table(header, LeftThenRight(header.size()), rows);
  doc.List(verdicts);
  const double narrowing = MedianNarrowing(x, sobol, s2);
  doc.Paragraph("The 95 % intervals of ST of `rmse_deg` at 2N are narrower than at N by a median factor of " +
                Sig(narrowing, 3, "n/a") + " over the inputs and controllers (1/sqrt(N) predicts " +
                Sig(std::sqrt(2.0), 3) + "), the extrapolation behind the N at which two inputs would separate.");
  FirstOrderChecks(x, s2, doc, " at 2N");
}

}  // namespace

void SobolSection(const ReportContext& x, Doc& doc) {
  if (!x.included.sobol) {
    if (x.included.sobol_refused.empty()) return;
    doc.Heading(2, "Which input matters: Sobol indices");
    doc.Paragraph(x.included.sobol_refused);
    return;
  }
  const StudySummary& study = *x.included.sobol;
  const SobolSummary& sobol = *study.sobol;
  const std::uint64_t n = sobol.base_samples, k = x.study.inputs.size();
  const std::uint64_t runs = sobol.runs_per_controller;
  doc.Heading(2, "Which input matters: Sobol indices");
  const PerformanceSummary perf = study.performance.value_or(PerformanceSummary());
  const std::string noise =
      sobol.design.find(kCommonNoise) != std::string::npos
          ? std::string(kCommonNoise) + ", so that it adds no variance to the differences f(A_B^i) - f(A) the "
                                        "indices are estimated from."
          : std::string("each run had its own noise seed (a study run before the noise was made common within "
                        "each base row), which adds noise variance to every index.");
  doc.Paragraph(std::string(x.included.sobol_is_own ? "This study's runs follow"
                                                    : "From the study in `sobol/` (the same study with "
                                                      "`mc.sensitivity=sobol`: its study_hash is this study's), "
                                                      "whose runs follow") +
                " the Saltelli design: N = " + std::to_string(n) + " base samples, k = " + std::to_string(k) +
                " inputs, N (k + 2) = " + std::to_string(runs) + " runs per controller (" + std::to_string(runs * x.nc) +
                " simulations, " + Sig(perf.wall_s, 3, "n/a") + " s wall on " + std::to_string(perf.threads_per_rank) +
                " thread(s) x " + std::to_string(perf.ranks) + " rank(s)). First-order index S_i: "
                "the share of the metric's variance explained by input i alone (Saltelli 2010 estimator); total "
                "index ST_i: the share that involves input i, interactions included (Jansen). An ST_i near 0 means "
                "the input could be fixed at any value of its range without changing the metric's spread; ST_i - S_i "
                "is the part from interactions. Brackets: 95 % bootstrap intervals over the base rows (" +
                std::to_string(x.study.mc.bootstrap) + " resamples). Each first-order index is estimated a second "
                "time from the same runs, by Jansen's (1999) S_i = 1 - mean_n (f(B)_n - f(A_B^i)_n)^2 / (2 V); the "
                "remarks below the tables name every index where an interval lies wholly below 0 (no index can) or "
                "the two estimators' intervals do not overlap. Sensor noise: " + noise);
  // One table per metric, the controllers side by side: with every metric
  // in one table the columns would not fit a page's width.
  std::vector<std::string> header = {"input"};
  for (size_t c = 0; c < x.nc; ++c) {
    header.push_back(x.label(c) + " S");
    header.push_back(x.label(c) + " ST");
  }
  // The table of one output: `of(c)` its indices for controller c (null: n/a).
  const auto table = [&](const std::string& output, const auto& of) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& input : x.study.inputs) {
      std::vector<std::string> row = {"`" + input.option + "`"};
      for (size_t c = 0; c < x.nc; ++c) {
        const SobolMetricSummary* ix = of(c);
        row.push_back(ix ? Narrow(ix->first.at(input.option), 3) + " " +
                               NarrowInterval(ix->first_interval(input.option), 3)
                         : "n/a");
        row.push_back(ix ? Narrow(ix->total.at(input.option), 3) + " " +
                               NarrowInterval(ix->total_interval(input.option), 3)
                         : "n/a");
      }
      rows.push_back(row);
    }
    doc.Heading(3, "Sobol indices of `" + output + "`");
    doc.Table(header, LeftThenRight(header.size()), rows);
  };
  for (int m : kSobolShown) table(MetricName(m), [&](size_t c) { return &sobol.of(x.name(c), m); });
  // The robustness of each requirement, when the Sobol study has them: over
  // the base rows whose runs all completed with a finite rho.
  bool any_rho = false;
  for (const auto& r : x.study.requirements) {
    const std::string column = "rho_" + r.name();
    if (!sobol.rho_of(x.name(0), column)) continue;
    any_rho = true;
    table(column, [&](size_t c) { return sobol.rho_of(x.name(c), column); });
  }
  if (any_rho)
    doc.Paragraph("The indices of a requirement's robustness `rho_NAME` are over the base rows whose runs all "
                  "completed with a finite rho (a row with a fault or an infinite rho is dropped): they apportion "
                  "the spread of the margin, not the probability of violating the requirement.");
  FirstOrderRanking(x, sobol, doc);
  FirstOrderChecks(x, sobol, doc);
  SobolAtTwiceN(x, sobol, doc);
}

namespace {

// A difference with its sign, "+0.0712".
std::string Signed(double v, int digits) { return v == 0 ? "0" : (v > 0 ? "+" : "") + Sig(v, digits, "n/a"); }

std::vector<std::string> WorstChangeRow(const std::string& label, const WorstcaseController& a,
                                        const WorstcaseController& b) {
  const WorstChange change = CompareWorst(a.worst, b.worst);
  const bool same = a.inputs.items == b.inputs.items;
  return {label, Sig(a.worst, 4, "n/a"), std::to_string(a.evaluations), Sig(b.worst, 4, "n/a"),
          std::to_string(b.evaluations), Signed(change.moved, 3), Signed(change.moved_pct, 2) + " %",
          std::string(change.holds ? "holds" : "moved") + (same ? " (the same inputs)" : "")};
}

// The worst case searched again at a larger budget (DIR/worstcase/double).
void WorstAtLargerBudget(const ReportContext& x, Doc& doc) {
  if (!x.included.worstcase_double) {
    if (!x.included.worstcase_double_refused.empty()) doc.Paragraph(x.included.worstcase_double_refused);
    return;
  }
  const WorstcaseSummary &once = *x.included.worstcase, &twice = *x.included.worstcase_double;
  doc.Paragraph("At a larger budget: the same search in `worstcase/double/` (its study_hash is this study's, the "
                "same metric and box) with a budget of " + std::to_string(twice.budget) + " evaluations per controller "
                "against " + std::to_string(once.budget) + " (x" + Sig(static_cast<double>(twice.budget) / once.budget, 3) +
                "; searched in " + Sig(twice.wall_s, 3, "n/a") + " s). The largest found holds when it moves by at "
                "most " + Sig(kWorstHoldsPct, 2) + " % (the tolerance within which the polishes are said to agree):");
  std::vector<std::vector<std::string>> rows;
  for (size_t c = 0; c < x.nc; ++c) {
    const WorstcaseController *a = once.find(x.name(c)), *b = twice.find(x.name(c));
    if (!a || !b) continue;
    rows.push_back(WorstChangeRow(x.label(c), *a, *b));
  }
  const int metric = FindMetric(once.metric);
  const std::string unit = metric >= 0 ? std::string(" (") + MetricUnit(metric) + ")" : "";
  doc.Table({"controller", "largest found" + unit, "evaluations", "at the larger budget" + unit, "evaluations",
             "moved" + unit, "moved %", "holds"},
            "lrrrrrrl", rows);
}

}  // namespace

// The worst case of `tra worstcase` (DIR/worstcase) beside the worst sample.
void WorstCaseSection(const ReportContext& x, Doc& doc) {
  if (!x.included.worstcase) {
    if (x.included.worstcase_refused.empty()) return;
    doc.Heading(2, "Worst case");
    doc.Paragraph(x.included.worstcase_refused);
    return;
  }
  const WorstcaseSummary& w = *x.included.worstcase;
  doc.Heading(2, "Worst case");
  doc.Paragraph("From `worstcase/` (`tra worstcase` on the same study: its study_hash is this study's): the largest `" + w.metric +
                "` over the box of the uncertain inputs (uniform inputs over their range, normal and lognormal ones "
                "within " + FormatDouble(w.sigma_bound) + " sigma), by NLopt's GN_DIRECT_L "
                "then LN_BOBYQA, on the study's sensor noise; its report lists the inputs, `worst_<controller>.ini` "
                "replays them with `tra simulate`. Searched in " + Sig(w.wall_s, 3, "n/a") + " s.");
  std::vector<std::vector<std::string>> rows;
  for (size_t c = 0; c < x.nc; ++c) {
    const WorstcaseController* r = w.find(x.name(c));
    if (!r) continue;
    std::string inputs;
    for (const auto& [name, value] : r->inputs.items)
      inputs += (inputs.empty() ? "" : ", ") + name + " = " + Sig(value, 4, "n/a");
    rows.push_back({x.label(c), Sig(r->nominal, 4, "n/a"), Sig(r->worst, 4, "n/a"),
                    r->worst_sample ? Sig(r->worst_sample->value, 4, "n/a") + " (run " + Count(r->worst_sample->run) + ")"
                                    : "-",
                    std::to_string(r->evaluations), inputs});
  }
  doc.Table({"controller", "nominal", "worst case", "worst Monte Carlo sample", "evaluations", "worst inputs"},
            "lrrrrl", rows);
  std::vector<std::string> headlines;
  for (size_t c = 0; c < x.nc; ++c)
    if (const WorstcaseController* r = w.find(x.name(c)); r && !r->headline.empty())
      headlines.push_back(x.label(c) + ": " + r->headline + ".");
  if (!headlines.empty()) doc.List(headlines);
  WorstAtLargerBudget(x, doc);
}

void ControlAuthority(const ReportContext& x, Doc& doc) {
  doc.Heading(2, "Control authority");
  doc.Paragraph("With the mass resting at an end stop and phi = 0 the disturbance is f_r = l_max m g / J_m, while the "
                "actuator can oppose at most l u_max: their ratio R = l_max m g / (J_m l u_max) above 1 means that no "
                "controller can hold the roll near level once the mass has slid to the wing tip (the roll then falls "
                "until cos(phi) is small enough, or the mass leaves the stop). Nominal R = " +
                Sig(x.pass.nominal_ratio, 3) + ". Completed runs by R, with the fraction that lost control "
                "(departure_deg > " + Sig(x.study.mc.loss_band_deg, 3) + " deg) and that failed the requirements:");
  std::vector<std::string> header = {"R"};
  for (size_t c = 0; c < x.nc; ++c) {
    header.push_back(x.label(c) + " runs");
    header.push_back(x.label(c) + " lost control");
    header.push_back(x.label(c) + " failed");
  }
  std::vector<std::vector<std::string>> rows;
  for (size_t b = 0; b < kAuthorityBins; ++b) {
    const auto& bin = x.pass.authority[b];
    std::vector<std::string> row = {AuthorityBinLabel(b)};
    for (size_t c = 0; c < x.nc; ++c) {
      const double n = static_cast<double>(bin.completed[c]);
      row.push_back(std::to_string(bin.completed[c]));
      row.push_back(bin.completed[c] ? Pct(bin.lost[c] / n) : "-");
      row.push_back(bin.completed[c] ? Pct(bin.failed[c] / n) : "-");
    }
    rows.push_back(row);
  }
  doc.Table(header, LeftThenRight(header.size()), rows);
}

}  // namespace tra::montecarlo
