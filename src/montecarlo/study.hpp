// A Monte Carlo study: the base parameters (defaults, then a study file, then
// --section.key=value), the uncertain inputs ([uncertain] section), the
// requirements and the settings of the [mc] section (or --mc.key=value).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "config/settings.hpp"
#include "model/params.hpp"
#include "montecarlo/distribution.hpp"
#include "montecarlo/sampler.hpp"
#include "io/study_requirements.hpp"

namespace tra::montecarlo {

/// The per-run quantities of runs.csv and summary.json: docs/model.md section 6,
/// then five the Monte Carlo adds (from the grid rows of the run, docs/model.md
/// section 11): max_abs_phi_deg = max_k |phi(t_k)|, max_abs_e_deg = max_k
/// |phi(t_k) - phi_d(t_k)|, final_abs_e_deg = |phi - phi_d| at the last row,
/// departure_deg = min |phi(t_k) - phi_d(t_k)| over the rows of the last
/// mc.loss_window seconds (the loss-of-control measure, LostControl in run.hpp),
/// mass_events = number of mass events. For every one of them lower is better.
enum Metric : int {
  kRmseDeg, kRmseRad, kEffort, kTvU, kMaxAbsU, kSaturatedFraction, kOvershootPct, kSettlingTime,
  kMaxAbsPhiDeg, kMaxAbsEDeg, kFinalAbsEDeg, kDepartureDeg, kMassEvents, kMetricCount
};
/// Key in runs.csv and summary.json ("rmse_deg", ...).
const char* MetricName(int metric);
/// Unit for the report ("deg", "rad^2/s^3", "-").
const char* MetricUnit(int metric);
/// The metric named `name`, or -1.
int FindMetric(const std::string& name);

/// One clause of mc.fail_if: `METRIC OP NUMBER` with OP one of < <= > >= == !=.
struct Requirement {
  int metric = kRmseDeg;
  std::string op;
  double threshold = 0;
  std::string text;  ///< canonical "rmse_deg > 1.5"
  /// True when a run with this value of the metric fails the requirement.
  /// A missing value (NaN) fails: a requirement that cannot be checked is not met.
  bool Violated(double value) const;
};

/// mc.fail_if: clauses separated by commas; a run fails when any clause holds
/// or when it did not complete (status other than ok).
/// @throws std::invalid_argument naming the clause and the rule.
std::vector<Requirement> ParseRequirements(const std::string& text);

/// The defaults of the loss-of-control rule (docs/model.md section 11): a run
/// whose tracking error stays above 5 deg over its last 2 s lost control.
inline constexpr double kDefaultLossWindow = 2;
inline constexpr double kDefaultLossBandDeg = 5;

/// mc.sensitivity: which sensitivity measure the study computes besides the statistics.
enum class Sensitivity {
  kSpearman,  ///< Spearman's rho of every input with every metric, from any design
  kSobol,     ///< also Sobol indices: the runs follow the Saltelli design (sobol.hpp), mc.runs = N (k + 2)
};

/// mc.estimator: how the study estimates a probability.
enum class Estimator {
  kCrude,   ///< mc.runs independent (or lhs, sobol) samples, every statistic of summary.json
  kSubset,  ///< subset simulation (subset.hpp) of one requirement's P(rho < 0), per controller
};

/// The [mc] settings. Defaults written here, rules in McTable(); Validate() checks them.
struct McOptions {
  std::uint64_t runs = 1000;                      ///< mc.runs: samples (each run with every controller)
  std::uint64_t seed = 1;                         ///< mc.seed: the study's seed
  Sampling sampling = Sampling::kRandom;          ///< mc.sampling: random|lhs|sobol
  int threads = 0;                                ///< mc.threads: 0 = every hardware thread (not part of the result)
  std::vector<ControllerType> controllers = {ControllerType::kPid, ControllerType::kAismc};  ///< mc.controllers
  std::vector<Requirement> fail_if;               ///< mc.fail_if
  int envelope_points = 201;                      ///< mc.envelope_points: time points of the phi(t) envelope
  int worst = 3;                                  ///< mc.worst: worst runs per controller re-simulated in the report
  /// mc.crosscheck: samples simulated again with CVODE (sim.method=adams) when
  /// the study's method is another; their largest differences go into
  /// summary.json and the report, and a difference beyond the contract
  /// (1e-6 rad, 1e-6 m) fails the command.
  std::uint64_t crosscheck = 8;
  /// mc.loss_window [s] and mc.loss_band_deg [deg]: a completed run lost
  /// control when its tracking error |phi - phi_d| stays outside the band over
  /// the last loss_window seconds of the run, a sustained departure
  /// (departure_deg > loss_band_deg; LostControl in run.hpp, docs/model.md section 11).
  double loss_window = kDefaultLossWindow;
  double loss_band_deg = kDefaultLossBandDeg;
  /// mc.bootstrap: replicates of the (Poisson) bootstrap behind the intervals of the metric means.
  int bootstrap = 1000;
  Sensitivity sensitivity = Sensitivity::kSpearman;  ///< mc.sensitivity
  std::uint64_t checkpoint_runs = 10000;  ///< mc.checkpoint_runs: a checkpoint at least every this many runs (not part of the result)
  double checkpoint_s = 2;                ///< mc.checkpoint_s: and at least every this many seconds [s] (not part of the result)
  /// mc.shard = K/N: this process runs the K-th (1-based) of N contiguous
  /// ranges of the runs (ShardRange) into a shard folder; 0/0: every run.
  /// Not part of the result, so not in study.ini.
  std::uint64_t shard = 0, shards = 0;
  Estimator estimator = Estimator::kCrude;  ///< mc.estimator: crude|subset
  /// mc.subset.*, of estimator = subset (SubsetSimulationOptions in requirements/subset_simulation.hpp):
  std::string subset_requirement;                ///< mc.subset.requirement: NAME of [requirements]
  double subset_level_probability = 0.1;         ///< mc.subset.level_probability: p0
  std::uint64_t subset_samples_per_level = 1000;  ///< mc.subset.samples_per_level: N
  int subset_max_levels = 12;                    ///< mc.subset.max_levels: levels at most, level 0 included
  std::string title = "Robustness Monte Carlo";   ///< mc.title: the report's title
  /// mc.origin: the study file the study was started from (kept in DIR/study.ini,
  /// so that a resumed or replayed study names the same origin). Metadata only.
  std::string origin;

  /// @throws config::InvalidOption "mc.runs must be >= 1, is 0".
  void Validate() const;
};

/// The integrator of a Monte Carlo study unless it names one: the explicit
/// dopri5, which meets the accuracy contract with a larger margin than CVODE
/// at a fraction of its cost per sampled simulation (reports/performance,
/// "Default tolerances"); tra simulate and reproduce stay on CVODE Adams.
inline constexpr Method kEnsembleMethod = Method::kDopri5;

/// The [mc] keys (also --mc.key=value).
const config::OptionTable<McOptions>& McTable();

/// One entry of [uncertain].
struct UncertainInput {
  std::string option;         ///< a simulate option, e.g. "mass.m"
  Distribution distribution;
  std::string note;           ///< the comment lines above the entry (why this range), '#' stripped
  std::string source;         ///< "FILE:LINE" or "--uncertain.mass.m"
  bool numeric_choice = false;  ///< a choice whose values are all numbers
  /// The value of run i's text for statistics: the number, or for a choice of
  /// words the 0-based index of the first equal value.
  double NumericValue(const std::string& text) const;
};

struct Study {
  Params base;                        ///< every run starts from these
  std::vector<UncertainInput> inputs;  ///< in file order, then command-line additions
  /// The comment block just below the [uncertain] header, ended by a blank
  /// line: why this uncertainty set (shown in the report).
  std::string uncertain_note;
  /// The [requirements] section (NAME = FORMULA), in file order, then command-line additions.
  requirements::StudyRequirements requirements;
  McOptions mc;
  std::string study_file;             ///< as given ("" for none)
  std::vector<std::string> warnings;  ///< e.g. a distribution whose tails give invalid parameters
};

/// What a study is read into: the model options, [mc], [uncertain]
/// (any model option as OPTION = DIST) and [requirements] (NAME = FORMULA),
/// each a group of the command line.
struct StudyInput {
  StudyInput();
  StudyInput(const StudyInput&) = delete;
  StudyInput& operator=(const StudyInput&) = delete;
  std::vector<config::Group*> groups() { return {&model, &options, &uncertain, &requirements, &retired}; }

  /// The model's defaults except sim.method = dopri5 (kEnsembleMethod), the
  /// ensemble commands' integrator; a study file or --sim.method overrides it.
  Params base;
  McOptions mc;
  config::TableGroup<Params> model;
  config::TableGroup<McOptions> options;
  config::RawGroup uncertain;  ///< "uncertain." + option; `--uncertain.OPTION=none` removes one
  requirements::RequirementsGroup requirements;  ///< "requirements." + NAME
  /// Keys that are no longer options, refused with what replaced them (mc.lost_control_deg).
  class RetiredKeys : public config::Group {
   public:
    std::vector<std::string> Keys() const override;
    bool Takes(const std::string& key) const override;
    /// @throws std::invalid_argument naming the key and the options that replaced it.
    void Apply(const config::Setting& setting) override;
  } retired;
};

/// The study from loaded settings (Settings::Load(input.groups())).
/// @param origin_from_study_file mc.origin defaults to the study file given
///        (false when the study file is a folder's study.ini being resumed or replayed).
/// @throws UsageError naming the file and line, or the option, and the rule.
Study MakeStudy(const config::Settings& settings, const StudyInput& input, bool origin_from_study_file = true);

/// The study of the study file `path` alone, as `tra montecarlo PATH` reads it
/// without further options.
/// @throws UsageError naming the file and line, or the option, and the rule.
Study ReadStudy(const std::string& path);

/// The study as a study file that ReadStudy reads back to the same study
/// (every model option as used, [mc] without threads, [uncertain] with its
/// notes, [requirements] in canonical form when there are any). It is
/// DIR/study.ini of every study.
std::string StudyIni(const Study& study);

/// The hash of what a study studies, to tell whether two result folders
/// belong to the same study: 16 hexadecimal digits of FNV-1a 64 over the
/// resolved text of its model options (ToIni of the nominal parameters),
/// mc.controllers, mc.fail_if, mc.loss_window, mc.loss_band_deg, its
/// [uncertain] inputs (option = distribution) and, when there are any, its
/// [requirements] (NAME = canonical formula; a study without them keeps the
/// hash it had before requirements existed). Not in it: how the inputs are
/// sampled and summarised (mc.runs, mc.seed, mc.sampling, mc.sensitivity,
/// mc.bootstrap, ...), the title, the notes and the settings that never change
/// a result (threads, checkpoints). So the Monte Carlo study of a study file,
/// its Sobol study (mc.sensitivity=sobol, other mc.runs) and `tra worstcase` on
/// it have the same hash, written as "study_hash" into each one's summary.json.
std::string StudyHash(const Study& study);

/// The sampler of the study's runs: mc.sampling, mc.seed, mc.runs, one
/// dimension per input, the Saltelli design when mc.sensitivity = sobol.
/// @throws std::invalid_argument if the runs do not fit the design.
Sampler StudySampler(const Study& study);

/// Sobol base samples N = mc.runs / (k + 2), or 0 without mc.sensitivity = sobol.
std::uint64_t SobolBaseSamples(const Study& study);

/// The sensor-noise seed of run i: RunNoiseSeed(mc.seed, i), except in the
/// Saltelli design (mc.sensitivity = sobol), where the noise is common within
/// each base row: every run of base row n = i / (k + 2) (its A, B and A_B^j
/// points) has RunNoiseSeed(mc.seed, n), so that the noise adds no variance
/// to the differences f(A_B^j) - f(A) the Sobol estimators are built on.
std::uint64_t StudyNoiseSeed(const Study& study, std::uint64_t run);

/// Params of run i before the controller is chosen: the base with the
/// sampled values and sensor.seed = StudyNoiseSeed(study, i). The texts
/// applied are returned in `texts` (FormatDouble of the number, or the choice).
/// @throws std::invalid_argument if a value is refused by its option.
Params SampleParams(const Study& study, const Sampler& sampler, std::uint64_t run, std::vector<std::string>& texts);

/// The most shards a study is split into (mc.shard = K/N, N at most this).
inline constexpr std::uint64_t kMaxShards = 1000000;

/// The runs [first, end) of a shard, or of the whole study.
struct RunRange {
  std::uint64_t first = 0, end = 0;
  std::uint64_t size() const { return end - first; }
};

/// The runs of shard K of N (mc.shard): with M units, the runs (or, in the
/// Saltelli design, the base rows of k + 2 runs each, which a shard never
/// splits), shard K holds units floor((K-1) M / N) .. floor(K M / N) - 1.
/// Without mc.shard: every run.
RunRange ShardRange(const Study& study);
/// ShardRange of shard k of n of the study (whatever its mc.shard).
RunRange ShardRange(const Study& study, std::uint64_t k, std::uint64_t n);
/// The units a study is sharded by: base rows in the Saltelli design, else runs.
std::uint64_t ShardUnits(const Study& study);

/// Params of one (run, controller): SampleParams with controller.type set.
Params WithController(const Params& run_params, ControllerType controller);

}  // namespace tra::montecarlo
