// summary.json of a study as types: what the accumulator computes
// (StudyAccumulator::Summary), what the engine writes (ToJson) and what the
// report and the command read back (ReadSummary), one schema for all three.
// A number that is not finite is null in the file and NaN here.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "montecarlo/crosscheck.hpp"
#include "montecarlo/stats.hpp"
#include "montecarlo/study.hpp"

namespace tra::montecarlo {

/// A two-sided interval; NaN ends where it is not defined.
struct Interval {
  double lo = kNaN, hi = kNaN;
};

/// Values by name in file order (an input's Spearman rho, its Sobol index).
struct NamedValues {
  std::vector<std::pair<std::string, double>> items;
  /// The value of `name`, NaN if absent.
  double at(const std::string& name) const;
  void set(const std::string& name, double value) { items.emplace_back(name, value); }
};

/// The smallest or largest value of a metric and the first run that gave it.
struct Extreme {
  double value = kNaN;
  std::uint64_t run = 0;
};

/// The statistics of one metric over a set of runs.
struct MetricSummary {
  std::uint64_t n = 0;
  double mean = kNaN, std = kNaN;
  Interval ci95_mean;
  double p5 = kNaN, p50 = kNaN, p95 = kNaN, p99 = kNaN;
  std::optional<Extreme> min, max;  ///< none when n = 0
};

/// A paired difference d = other - baseline of one metric: its statistics,
/// the share of samples where the other controller is better (d < 0) and tied.
struct PairedMetric : MetricSummary {
  double fraction_other_better = kNaN;
  Interval wilson95_other_better;
  double fraction_tied = kNaN;
};

/// A proportion k of n with its 95 % Wilson interval.
struct Proportion {
  std::uint64_t count = 0;
  double probability = kNaN;
  Interval wilson95;
};

struct ClauseSummary {
  std::string clause;  ///< the requirement's text
  std::uint64_t violations = 0;
  double probability = kNaN;
  Interval wilson95;
};

struct FailureSummary {
  std::uint64_t failed = 0;
  double probability = kNaN;
  Interval wilson95;
  std::vector<ClauseSummary> clauses;  ///< one per mc.fail_if clause
  Proportion faults;
};

struct ListedFault {
  std::uint64_t run = 0;
  std::string status, message;
};

struct FaultsSummary {
  std::uint64_t count = 0;
  std::vector<std::pair<std::string, std::uint64_t>> by_status;  ///< in the order of the status names
  std::vector<ListedFault> first;  ///< the first kFaultsListed
};

struct LostControlSummary {
  std::string criterion;
  std::uint64_t count = 0, of_completed = 0;
  double probability = kNaN;  ///< over the completed runs
  Interval wilson95;
};

/// One requirement of the study's [requirements] for one controller: the
/// probability that a run violates it, P(rho < 0), over every run (a run
/// that did not complete counts as a violation: a requirement that cannot be
/// checked is not met), and the distribution of rho over the completed runs.
struct RequirementSummary {
  std::string name, formula;  ///< NAME and its canonical formula
  std::uint64_t runs = 0, violations = 0;
  double p_violation = kNaN;
  Interval p_violation_ci;  ///< 95 % Wilson interval
  std::uint64_t completed = 0;  ///< completed runs (each has a rho)
  std::uint64_t infinite = 0;   ///< of them, rho = +-inf (empty windows): not in the quantiles
  double p5 = kNaN, p50 = kNaN, p95 = kNaN;  ///< quantiles of the finite rho (DDSketch)
  /// P(rho < x) over every run at the thresholds x (both ends of every
  /// occupied bin, increasing x), with 95 % Wilson bands: the probability of
  /// violating the requirement tightened (x > 0) or loosened (x < 0) by x.
  struct Point {
    double x = kNaN, p = kNaN, lo = kNaN, hi = kNaN;
  };
  std::vector<Point> curve;
};

struct WorstRun {
  std::uint64_t run = 0;
  double rmse_deg = kNaN;
};

struct ControllerSummary {
  std::string name;  ///< "pid", "aismc"
  std::uint64_t runs = 0, ok = 0;
  FaultsSummary faults;
  LostControlSummary lost_control;
  FailureSummary failure;
  std::array<MetricSummary, kMetricCount> metrics;               ///< over every completed run
  std::array<MetricSummary, kMetricCount> metrics_kept_control;  ///< over those that kept control
  std::vector<WorstRun> worst_rmse_deg;                          ///< largest RMSE first
  std::array<NamedValues, kMetricCount> spearman;                ///< per metric: rho of each input
  std::vector<RequirementSummary> requirements;                  ///< one per [requirements] entry; none: no key
};

/// Counts of an event (failure, loss of control) on the paired samples.
struct PairCounts {
  std::uint64_t both = 0, only_baseline = 0, only_other = 0, neither = 0;
};

struct PairSummary {
  std::string baseline, other, difference;  ///< names; difference "other - baseline"
  PairCounts failures, lost_control;
  std::array<PairedMetric, kMetricCount> metrics;
};

struct MostInfluential {
  std::string metric, input, controller;
  double rho = kNaN;
};

struct SobolMetricSummary {
  std::uint64_t n = 0;
  double variance = kNaN;
  NamedValues first, total;
  std::vector<std::pair<std::string, Interval>> first_ci95, total_ci95;
  /// The second first-order estimate (Jansen 1999), from the same runs; empty
  /// in a summary.json written before it was recorded.
  NamedValues first_jansen;
  std::vector<std::pair<std::string, Interval>> first_jansen_ci95;
  Interval first_interval(const std::string& input) const;
  Interval total_interval(const std::string& input) const;
  Interval first_jansen_interval(const std::string& input) const;
};

struct SobolSummary {
  std::uint64_t base_samples = 0, runs_per_controller = 0;
  std::string design, first_order, first_order_jansen, total, ci95, ranks;  ///< the estimators and the ranking rule, as text
  /// Per controller (name, indices per metric).
  std::vector<std::pair<std::string, std::array<SobolMetricSummary, kMetricCount>>> controllers;
  /// Per controller, in the order of `controllers`: the indices of each
  /// requirement's robustness as ("rho_NAME", indices), in the study's order
  /// (summary.json: beside the metrics, under the runs.csv column's name);
  /// empty without requirements.
  std::vector<std::vector<std::pair<std::string, SobolMetricSummary>>> rho;
  /// The indices of `metric` for controller `name`.
  /// @throws std::out_of_range if the controller is not there.
  const SobolMetricSummary& of(const std::string& name, int metric) const;
  /// The indices of column `column` ("rho_NAME") for controller `name`; null if absent.
  const SobolMetricSummary* rho_of(const std::string& name, const std::string& column) const;
};

/// The only part that depends on the machine, the threads, the ranks and the lanes.
struct PerformanceSummary {
  std::string note = "the only part of summary.json that depends on the machine, the threads, the ranks and the lanes";
  double wall_s = 0;
  int sessions = 1;
  double session_wall_s = 0, session_simulation_s = 0, session_simulation_cpu_s_rank0 = 0;
  std::uint64_t session_runs = 0;
  double runs_per_s = 0, simulations_per_s = 0;
  std::uint64_t threads_per_rank = 1;
  int ranks = 1;
  int lanes = 1;  ///< sim.lanes as run (auto resolved)
  /// A study merged from shards (tra montecarlo --merge): their number; the
  /// times, sessions and runs are then sums over the shards. 0: one study.
  std::uint64_t shards = 0;
};

struct StudySummary {
  std::string title;
  /// StudyHash of the study (study.hpp): which folders belong to the same study;
  /// empty when read from a summary.json written before it was recorded.
  std::string study_hash;
  nlohmann::ordered_json study;   ///< the study as run (descriptive: nominal parameters, inputs, settings)
  nlohmann::ordered_json method;  ///< how each statistic is computed (descriptive text)
  std::uint64_t runs = 0;
  std::vector<ControllerSummary> controllers;  ///< in the order of mc.controllers
  std::vector<PairSummary> paired;             ///< each other controller against the first
  std::optional<MostInfluential> most_influential;
  std::optional<SobolSummary> sobol;            ///< mc.sensitivity = sobol
  std::optional<PerformanceSummary> performance;
  std::optional<CrosscheckResult> crosscheck;  ///< mc.crosscheck of a study not run on CVODE

  /// The controller named `name`.
  /// @throws std::out_of_range if it is not in the summary.
  const ControllerSummary& of(const std::string& name) const;
};

void to_json(nlohmann::ordered_json& j, const StudySummary& s);
void from_json(const nlohmann::ordered_json& j, StudySummary& s);

/// summary.json's "performance" (also a shard's, shard.json) and back.
/// @throws nlohmann::ordered_json::exception for a missing key or a wrong type.
nlohmann::ordered_json PerformanceJson(const PerformanceSummary& performance);
PerformanceSummary ReadPerformance(const nlohmann::ordered_json& json);

/// summary.json's text (two-space indent, a final line break).
std::string SummaryText(const StudySummary& summary);

/// Reads PATH (a summary.json of tra montecarlo) through InputFile.
/// @throws UsageError naming PATH and what is wrong (not JSON, a key missing or of the wrong type).
StudySummary ReadSummary(const std::string& path);

}  // namespace tra::montecarlo
