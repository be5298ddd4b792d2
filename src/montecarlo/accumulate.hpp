// The statistics of a study, accumulated record by record in run-index order
// (so they are the same for any thread count, rank count or interruption),
// in memory that does not grow with the number of runs.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "montecarlo/bootstrap.hpp"
#include "montecarlo/run.hpp"
#include "montecarlo/sobol.hpp"
#include "montecarlo/stats.hpp"
#include "montecarlo/study.hpp"
#include "montecarlo/summary.hpp"

namespace tra::montecarlo {

/// Relative accuracy of the metric quantiles (p5/p50/p95/p99) and of the
/// ranks behind Spearman's rho.
constexpr double kMetricSketchAlpha = 1e-3;
/// Relative accuracy of the phi(t) envelope's percentiles.
constexpr double kEnvelopeSketchAlpha = 5e-3;
/// Faults listed by run in summary.json (all are counted).
constexpr size_t kFaultsListed = 20;

struct FaultEntry {
  std::uint64_t run = 0;
  std::string status, message;
};

/// Everything kept for one controller.
struct ControllerStats {
  std::uint64_t runs = 0, ok = 0, failed = 0;
  std::uint64_t lost = 0;                          ///< completed runs that lost control (LostControl)
  std::map<std::string, std::uint64_t> by_status;  ///< faults by status
  std::vector<std::uint64_t> violations;           ///< per requirement clause, among ok runs
  std::array<Moments, kMetricCount> moments;
  std::vector<QuantileSketch> sketches;            ///< per metric
  std::array<Moments, kMetricCount> kept_moments;  ///< over the completed runs that kept control
  std::vector<QuantileSketch> kept_sketches;       ///< per metric, same runs
  std::vector<QuantileSketch> input_sketches;      ///< per uncertain input, over the ok runs (ranks)
  std::vector<std::pair<double, std::uint64_t>> worst;  ///< largest rmse_deg first (ties: lower run first)
  std::vector<FaultEntry> faults;                  ///< the first kFaultsListed
  std::vector<QuantileSketch> envelope;            ///< phi - phi_d [deg] per envelope time
  /// Per requirement: runs with rho < 0 or not completed, completed runs
  /// with rho = +-inf, and the finite rho (and -rho, for P(rho < x)) of the completed runs.
  std::vector<std::uint64_t> rho_violations, rho_infinite, rho_minus_inf;
  std::vector<QuantileSketch> rho_sketches, minus_rho_sketches;
};

/// The paired comparison of controller `other` with the baseline (the first
/// of mc.controllers) on the samples where both completed: d = other - baseline.
struct PairStats {
  size_t other = 1;
  std::array<Moments, kMetricCount> diff;
  std::vector<QuantileSketch> diff_sketches;
  std::array<std::uint64_t, kMetricCount> other_better{}, tied{};
  std::uint64_t both_failed = 0, only_baseline_failed = 0, only_other_failed = 0, neither_failed = 0;
  /// Loss of control on the samples where both completed.
  std::uint64_t both_lost = 0, only_baseline_lost = 0, only_other_lost = 0, neither_lost = 0;
};

/// Spearman's rho of each input with each metric, per controller: [c][input][metric].
using SpearmanTable = std::vector<std::vector<std::array<double, kMetricCount>>>;

/// What the second pass over runs.csv gives: Spearman's rho and the
/// bootstrap of every controller's metric means (group (2 c + set) *
/// kMetricCount + metric, set 0 = every completed run, 1 = those that kept control).
struct SecondPass {
  SpearmanTable spearman;
  std::unique_ptr<PoissonBootstrap> bootstrap;
  /// mc.sensitivity = sobol: [controller][metric], over the completed runs.
  std::vector<std::array<SobolIndices, kMetricCount>> sobol;
  /// mc.sensitivity = sobol: [controller][requirement], the indices of rho
  /// over the completed runs with a finite rho (a base row with a fault or an
  /// infinite rho is dropped, as one with a missing metric).
  std::vector<std::vector<SobolIndices>> sobol_rho;
};
/// Sobol indices of one metric from its values in run order (the Saltelli
/// design of k inputs; NaN for a missing value).
SobolIndices SobolFromRuns(const std::vector<double>& by_run, size_t k, int replicates, std::uint64_t seed);
/// The bootstrap group of (controller, set, metric) in SecondPass::bootstrap.
size_t BootstrapGroup(size_t controller, int set, size_t metric);

class StudyAccumulator {
 public:
  explicit StudyAccumulator(const Study& study);

  /// Adds a record's metrics and statuses; records must come in run order 0, 1, 2, ...
  /// @throws std::logic_error if one comes out of order.
  void Add(const RunRecord& record);
  /// Adds a record's envelope samples (not kept in runs.csv: a resumed study
  /// restores them from the checkpoint instead).
  void AddEnvelope(const RunRecord& record);

  std::uint64_t runs() const { return runs_; }
  const std::vector<ControllerStats>& controllers() const { return controllers_; }
  const std::vector<PairStats>& pairs() const { return pairs_; }

  /// The second pass over runs.csv: Spearman's rho, each value ranked by
  /// its mid-rank in the sketches of the first pass (ties within a bin of
  /// relative width 0.1 % share a rank), and the bootstrap of the metric
  /// means (mc.bootstrap replicates, weights from mc.seed).
  SecondPass ReadBack(const std::string& runs_csv) const;

  /// summary.json without its "performance" and "crosscheck" parts.
  StudySummary Summary(const SecondPass& pass) const;

  /// The envelope sketches as integers (checkpoint.json, shard.json).
  nlohmann::json EnvelopeState() const;
  /// Adds an EnvelopeState to the envelope (QuantileSketch::Merge): into an
  /// empty envelope it restores a checkpoint's; the states of the shards of
  /// a study, added, give the envelope of the whole study.
  /// @throws std::invalid_argument if the state does not fit the study.
  void MergeEnvelope(const nlohmann::json& state);

  /// envelope.csv: t,controller,n,phi_d_deg,e_p5,e_p25,e_p50,e_p75,e_p95,phi_p5,phi_p25,phi_p50,phi_p75,phi_p95
  /// (e = phi - phi_d in degrees; the phi columns are phi_d(t) + the e
  /// percentile, empty when the reference itself is uncertain).
  std::string EnvelopeCsv() const;

 private:
  const Study& study_;
  std::vector<double> envelope_times_;
  std::uint64_t runs_ = 0;
  std::vector<ControllerStats> controllers_;
  std::vector<PairStats> pairs_;
};

/// Whether any [uncertain] input changes the reference (then phi(t) has no
/// common phi_d(t) and the envelope is that of the error only).
bool ReferenceIsUncertain(const Study& study);

}  // namespace tra::montecarlo
