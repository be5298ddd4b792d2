#include "montecarlo/study.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "base/errors.hpp"
#include "base/number.hpp"
#include "base/text.hpp"
#include "model/options.hpp"
#include "montecarlo/random.hpp"
#include "montecarlo/run.hpp"
#include "montecarlo/sampler.hpp"
#include "montecarlo/subset.hpp"
#include "model/params_of.hpp"

namespace tra::montecarlo {
namespace {

using tra::Trim;

struct MetricInfo {
  const char* name;
  const char* unit;
};
constexpr MetricInfo kMetrics[kMetricCount] = {
    {"rmse_deg", "deg"},          {"rmse_rad", "rad"},          {"effort", "rad^2/s^3"},
    {"tv_u", "rad/s^2"},          {"max_abs_u", "rad/s^2"},     {"saturated_fraction", "-"},
    {"overshoot_pct", "%"},       {"settling_time", "s"},       {"max_abs_phi_deg", "deg"},
    {"max_abs_e_deg", "deg"},     {"final_abs_e_deg", "deg"},   {"departure_deg", "deg"},
    {"mass_events", "-"},
};

bool IsRealOption(const ParamsOption& o) {
  return o.choices.empty() && o.name != "sensor.seed" && o.name != "sensor.noise_file";
}

std::vector<ControllerType> ParseControllers(const std::string& text) {
  std::vector<ControllerType> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const std::string name = Trim(item);
    ControllerType type;
    if (name == "pid") {
      type = ControllerType::kPid;
    } else if (name == "aismc") {
      type = ControllerType::kAismc;
    } else {
      throw std::invalid_argument("mc.controllers must list pid and/or aismc separated by commas, has '" + name + "'");
    }
    if (std::find(out.begin(), out.end(), type) != out.end())
      throw std::invalid_argument("mc.controllers lists " + name + " twice");
    out.push_back(type);
  }
  if (out.empty()) throw std::invalid_argument("mc.controllers must list at least one of pid, aismc");
  return out;
}

using M = McOptions;

// An [mc] option of text (unit "-") read by `set` and written by `get`, in JSON as that text.
config::Option<M> TextOption(std::string name, std::string help, std::function<void(M&, const std::string&)> set,
                             std::function<std::string(const M&)> get) {
  config::Option<M> o;
  o.name = std::move(name);
  o.unit = "-";
  o.help = std::move(help);
  o.set = std::move(set);
  o.get = get;
  o.json = [get](const M& m) { return nlohmann::json(get(m)); };
  return o;
}

config::Option<M> ControllersOption() {
  return TextOption(
      "mc.controllers", "controllers run on every sample, the first is the baseline of the paired differences",
      [](M& m, const std::string& v) { m.controllers = ParseControllers(v); },
      [](const M& m) {
        std::string s;
        for (size_t i = 0; i < m.controllers.size(); ++i)
          s += (i ? "," : "") + std::string(ControllerName(m.controllers[i]));
        return s;
      });
}

config::Option<M> FailIfOption() {
  return TextOption(
      "mc.fail_if",
      "requirements, comma-separated clauses METRIC OP NUMBER (OP: < <= > >= == !=); a run fails when any "
      "holds or it does not complete (a rule on the summary metrics of a whole run; formulas over the signals "
      "are [requirements])",
      [](M& m, const std::string& v) { m.fail_if = ParseRequirements(v); },
      [](const M& m) {
        if (m.fail_if.empty()) return std::string("none");
        std::string s;
        for (size_t i = 0; i < m.fail_if.size(); ++i) s += (i ? ", " : "") + m.fail_if[i].text;
        return s;
      });
}

// mc.shard = K/N: the K-th of N contiguous run ranges; "none" (0/0) for the whole study.
void SetShard(M& m, const std::string& v) {
  const std::string text = Trim(v);
  if (text == "none") {
    m.shard = m.shards = 0;
    return;
  }
  const size_t slash = text.find('/');
  const std::string rule = "mc.shard must read K/N with whole numbers 1 <= K <= N, is '" + v + "'";
  if (slash == std::string::npos) throw std::invalid_argument(rule);
  std::uint64_t k = 0, n = 0;
  try {
    k = ParseUnsigned("mc.shard", Trim(text.substr(0, slash)));
    n = ParseUnsigned("mc.shard", Trim(text.substr(slash + 1)));
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument(rule);
  }
  if (k < 1 || n < 1 || k > n) throw std::invalid_argument(rule);
  if (n > kMaxShards)
    throw std::invalid_argument("mc.shard: N must be at most " + std::to_string(kMaxShards) + ", is " + std::to_string(n));
  m.shard = k;
  m.shards = n;
}

config::Option<M> ShardOption() {
  config::Option<M> o = TextOption(
      "mc.shard",
      "K/N: run only the K-th (1-based) of N contiguous ranges of the runs (a Sobol study by whole base rows) "
      "into a shard folder; tra montecarlo --merge joins the N shards into the study; none = every run",
      SetShard, [](const M& m) {
        return m.shards ? std::to_string(m.shard) + "/" + std::to_string(m.shards) : std::string("none");
      });
  o.in_ini = [](const M&) { return false; };  // not part of the result
  return o;
}

// A line of text for the report and study.ini: no comment sign, no line break.
config::Option<M> LineOption(std::string name, std::string help, std::string M::*field, bool required) {
  config::Option<M> o = config::Text<M>(name, "-", std::move(help), config::Field(field));
  o.check = [name, field, required](const M& m) {
    if (required && (m.*field).empty()) throw config::InvalidOption(name, name + " must not be empty");
    if ((m.*field).find_first_of("#\n\r") != std::string::npos)
      throw config::InvalidOption(name, name + " must not hold '#' or a line break");
  };
  if (!required) o.in_ini = [field](const M& m) { return !(m.*field).empty(); };
  return o;
}

// An option of subset simulation: in study.ini only when mc.estimator = subset,
// so that a crude study's study.ini is as it was before the estimator existed.
config::Option<M> SubsetOnly(config::Option<M> o) {
  o.in_ini = [](const M& m) { return m.estimator == Estimator::kSubset; };
  return o;
}

config::OptionTable<M> MakeMcTable() {
  using config::Bounds;
  using config::Field;
  using config::Integer;
  config::Option<M> threads =
      Integer<M, int>("mc.threads", "-",
                      "simulations at a time on this process; 0 = every hardware thread; results do not depend on it",
                      Field(&M::threads), Bounds::Closed(0, 4096));
  threads.in_ini = [](const M&) { return false; };
  // How often the finished runs are saved: a SIGKILL loses at most the runs
  // since the last checkpoint. Not part of the result, so not in study.ini.
  config::Option<M> checkpoint_runs = Integer<M, std::uint64_t>(
      "mc.checkpoint_runs", "-", "save the finished runs (runs.partial.csv, checkpoint.json) every this many runs",
      Field(&M::checkpoint_runs), Bounds::Closed(1, 1e15));
  checkpoint_runs.in_ini = threads.in_ini;
  config::Option<M> checkpoint_s = config::Real<M>(
      "mc.checkpoint_s", "s", "and every this many seconds of wall time", Field(&M::checkpoint_s),
      Bounds::Closed(0.1, 1e6));
  checkpoint_s.in_ini = threads.in_ini;
  return config::OptionTable<M>({
      LineOption("mc.title", "title of the report", &M::title, true),
      Integer<M, std::uint64_t>("mc.runs", "-", "number of samples; each is run with every controller",
                                Field(&M::runs), Bounds::Closed(1, 9007199254740992.0)),
      Integer<M, std::uint64_t>("mc.seed", "-",
                                "seed of the study: run i's inputs and noise seed depend on (seed, i) only",
                                Field(&M::seed)),
      config::Choice<M, Sampling>("mc.sampling",
                                  "independent, Latin hypercube, or digitally shifted Sobol points",
                                  Field(&M::sampling), SamplingChoices()),
      threads,
      ControllersOption(),
      FailIfOption(),
      Integer<M, int>("mc.envelope_points", "-", "time points of the phi(t) percentile envelope",
                      Field(&M::envelope_points), Bounds::Closed(2, 100000)),
      Integer<M, int>("mc.worst", "-", "worst runs per controller re-simulated and plotted in the report",
                      Field(&M::worst), Bounds::Closed(0, 20)),
      Integer<M, std::uint64_t>("mc.crosscheck", "-",
                                "samples re-simulated with CVODE (sim.method=adams) when sim.method is dopri5; a "
                                "difference beyond 1e-6 rad or 1e-6 m fails the command (exit 1); 0 = none",
                                Field(&M::crosscheck), Bounds::Closed(0, 1000000)),
      config::Choice<M, Sensitivity>(
          "mc.sensitivity",
          "spearman: Spearman's rho only; sobol: also first-order and total Sobol indices from the Saltelli design "
          "(mc.runs = N (k + 2) for N base samples and k uncertain inputs)",
          Field(&M::sensitivity), {{"spearman", Sensitivity::kSpearman}, {"sobol", Sensitivity::kSobol}}),
      config::Real<M>("mc.loss_window", "s",
                      "a completed run lost control when |phi - phi_d| stays above mc.loss_band_deg over its last "
                      "mc.loss_window seconds (a sustained departure; the metric departure_deg is the smallest error "
                      "there); its metrics are summarised apart from those of the runs that kept control",
                      Field(&M::loss_window), Bounds::Positive()),
      config::Real<M>("mc.loss_band_deg", "deg",
                      "the band of the loss-of-control rule: lost when departure_deg > mc.loss_band_deg",
                      Field(&M::loss_band_deg), Bounds::Positive()),
      Integer<M, int>("mc.bootstrap", "-",
                      "replicates of the Poisson bootstrap (fixed seed) behind the 95 % intervals of the metric means",
                      Field(&M::bootstrap), Bounds::Closed(100, 100000)),
      checkpoint_runs,
      checkpoint_s,
      ShardOption(),
      SubsetOnly(config::Choice<M, Estimator>(
          "mc.estimator",
          "crude: mc.runs samples and every statistic; subset: subset simulation (Au and Beck) of "
          "P(rho < 0) of the requirement mc.subset.requirement, per controller, for rare violations",
          Field(&M::estimator), {{"crude", Estimator::kCrude}, {"subset", Estimator::kSubset}})),
      SubsetOnly(config::Text<M>("mc.subset.requirement", "-",
                                 "mc.estimator=subset: the requirement (NAME of [requirements]) whose P(rho < 0) "
                                 "is estimated",
                                 Field(&M::subset_requirement))),
      SubsetOnly(config::Real<M>("mc.subset.level_probability", "-",
                                 "mc.estimator=subset: p0, the conditional probability of each level, in (0, 0.5]",
                                 Field(&M::subset_level_probability), Bounds::Positive())),
      SubsetOnly(Integer<M, std::uint64_t>(
          "mc.subset.samples_per_level", "-",
          "mc.estimator=subset: N, the runs of each level (N p0 chains of 1/p0 runs: N p0 must divide N)",
          Field(&M::subset_samples_per_level), Bounds::Closed(2, 1e9))),
      SubsetOnly(Integer<M, int>("mc.subset.max_levels", "-",
                                 "mc.estimator=subset: levels at most, level 0 included; the smallest "
                                 "probability reached is about p0^(max_levels - 1) / N",
                                 Field(&M::subset_max_levels), Bounds::Closed(1, 1000))),
      LineOption("mc.origin",
                 "the study file the study came from, kept by DIR/study.ini (default: the study file given)",
                 &M::origin, false),
  });
}

}  // namespace

const char* MetricName(int metric) { return kMetrics[metric].name; }
const char* MetricUnit(int metric) { return kMetrics[metric].unit; }
int FindMetric(const std::string& name) {
  for (int m = 0; m < kMetricCount; ++m)
    if (name == kMetrics[m].name) return m;
  return -1;
}

bool Requirement::Violated(double v) const {
  if (std::isnan(v)) return true;
  if (op == "<") return v < threshold;
  if (op == "<=") return v <= threshold;
  if (op == ">") return v > threshold;
  if (op == ">=") return v >= threshold;
  if (op == "==") return v == threshold;
  return v != threshold;
}

std::vector<Requirement> ParseRequirements(const std::string& text) {
  std::vector<Requirement> out;
  if (Trim(text).empty() || Trim(text) == "none") return out;
  std::stringstream ss(text);
  std::string clause;
  while (std::getline(ss, clause, ',')) {
    const std::string c = Trim(clause);
    if (c.empty()) throw std::invalid_argument("mc.fail_if has an empty clause in '" + text + "'");
    const size_t pos = c.find_first_of("<>=!");
    if (pos == std::string::npos)
      throw std::invalid_argument("mc.fail_if clause '" + c + "' must read METRIC OP NUMBER with OP one of < <= > >= == !=");
    size_t end = pos + 1;
    if (end < c.size() && c[end] == '=') ++end;
    Requirement r;
    r.op = c.substr(pos, end - pos);
    if (r.op == "=" || r.op == "!")
      throw std::invalid_argument("mc.fail_if clause '" + c + "': operator must be one of < <= > >= == !=");
    const std::string metric = Trim(c.substr(0, pos));
    r.metric = FindMetric(metric);
    if (r.metric < 0) {
      std::string names;
      for (int m = 0; m < kMetricCount; ++m) names += (m ? ", " : "") + std::string(MetricName(m));
      throw std::invalid_argument("mc.fail_if clause '" + c + "': unknown metric '" + metric + "' (one of " + names + ")");
    }
    r.threshold = ParseDouble("mc.fail_if clause '" + c + "': the threshold", c.substr(end));
    r.text = metric + " " + r.op + " " + FormatDouble(r.threshold);
    out.push_back(r);
  }
  return out;
}

const config::OptionTable<McOptions>& McTable() {
  static const config::OptionTable<McOptions> table = MakeMcTable();
  return table;
}

void McOptions::Validate() const {
  McTable().Check(*this);
  if (controllers.empty())
    throw config::InvalidOption("mc.controllers", "mc.controllers must list at least one controller");
}

double UncertainInput::NumericValue(const std::string& text) const {
  if (!distribution.is_choice() || numeric_choice) return ParseDouble(option, text);
  const auto& c = distribution.choices();
  const auto it = std::find(c.begin(), c.end(), text);
  if (it == c.end()) throw std::invalid_argument(option + ": '" + text + "' is not one of its choices");
  return static_cast<double>(it - c.begin());
}

namespace {

std::vector<std::string> ModelOptionNames() {
  std::vector<std::string> names;
  for (const auto& o : ModelOptions().options()) names.push_back(o.name);
  return names;
}

// One [uncertain] entry (or --uncertain.OPTION=DIST) as an input, checked
// against the option it samples and the study's nominal parameters.
UncertainInput MakeInput(const config::Setting& setting, const std::string& prefix, const Params& base) {
  const std::string option = setting.key.substr(prefix.size());
  auto fail = [&](const std::string& rule) -> UncertainInput {
    throw UsageError(setting.from_file() ? setting.source + ": uncertain." + option + ": " + rule
                                         : setting.source + ": " + rule);
  };
  const ParamsOption* spec = FindOption(option);
  if (!spec) return fail("unknown option '" + option + "' (any option of tra simulate --help)");
  if (option == "controller.type") return fail("the controllers are chosen by mc.controllers, not sampled");
  if (option == "sensor.seed") return fail("the noise seed of run i is derived from (mc.seed, i); it cannot be sampled");
  UncertainInput input;
  input.option = option;
  input.source = setting.source;
  input.note = Join(setting.note, "\n");
  try {
    input.distribution = Distribution::Parse(setting.value);
  } catch (const std::invalid_argument& e) {
    return fail(e.what());
  }
  if (!input.distribution.is_choice()) {
    if (!IsRealOption(*spec)) return fail(input.distribution.ToString() + " needs a real-valued option; use choice(...) for " + option);
    return input;
  }
  input.numeric_choice = true;
  for (const std::string& choice : input.distribution.choices()) {
    Params probe = base;
    try {
      SetOption(probe, option, choice);
    } catch (const std::invalid_argument& e) {
      return fail(std::string("choice value '") + choice + "' is refused: " + e.what());
    }
    try {
      ParseDouble(option, choice);
    } catch (const std::invalid_argument&) {
      input.numeric_choice = false;
    }
  }
  return input;
}

// The nominal study must be valid with every controller, and the requirements defined for its reference.
void CheckNominal(const Study& study) {
  for (ControllerType c : study.mc.controllers) {
    try {
      WithController(study.base, c).Validate();
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("the study's nominal parameters with controller.type=") + ControllerName(c) +
                       " are invalid: " + e.what());
    }
  }
  bool reference_sampled = false;
  for (const auto& input : study.inputs) reference_sampled = reference_sampled || input.option == "reference.type";
  if (study.base.reference.type != ReferenceType::kCosine || reference_sampled) return;
  for (const Requirement& r : study.mc.fail_if)
    if (r.metric == kOvershootPct || r.metric == kSettlingTime)
      throw UsageError("mc.fail_if clause '" + r.text + "': " + MetricName(r.metric) +
                       " is defined for a constant reference only (reference.type is cosine)");
}

// mc.estimator = subset: its requirement named, its settings valid, and none
// of the crude study's designs it does not follow.
void CheckEstimator(const Study& study) {
  const McOptions& mc = study.mc;
  if (mc.estimator != Estimator::kSubset) return;  // a crude study leaves mc.subset.* aside
  if (mc.subset_requirement.empty()) {
    std::string names;
    for (const auto& r : study.requirements) names += (names.empty() ? "" : ", ") + r.name();
    throw UsageError("mc.estimator=subset needs mc.subset.requirement = NAME, a requirement of the study's "
                     "[requirements] (has: " + (names.empty() ? "none" : names) + ")");
  }
  requirements::Find(study.requirements, "mc.subset.requirement = " + mc.subset_requirement, mc.subset_requirement);
  if (mc.sensitivity == Sensitivity::kSobol)
    throw UsageError("mc.estimator=subset and mc.sensitivity=sobol exclude each other: subset simulation "
                     "draws its own conditional samples, not the Saltelli design");
  if (mc.shards)
    throw UsageError("mc.estimator=subset and mc.shard exclude each other: the levels of a subset simulation "
                     "depend on each other and are not split into shards");
  if (mc.sampling != Sampling::kRandom)
    throw UsageError(std::string("mc.estimator=subset and mc.sampling=") + SamplingName(mc.sampling) +
                     " exclude each other: subset simulation draws independent normal points (mc.sampling=random)");
  if (study.inputs.empty())
    throw UsageError("mc.estimator=subset needs at least one [uncertain] input");
  try {
    SubsetOptions(mc).Validate();
  } catch (const std::invalid_argument& e) {
    std::string text = e.what();
    const std::string prefix = "subset simulation: ";
    if (text.rfind(prefix, 0) == 0) text = "mc.subset." + text.substr(prefix.size());
    throw UsageError(text);
  }
}

// The values of one input that RangeWarnings tries: every value of a choice;
// the extremes (quantiles 1e-9 and 1 - 1e-9) of a continuous distribution.
std::vector<std::string> ProbeValues(const Distribution& d) {
  if (d.is_choice()) return d.choices();
  return {FormatDouble(d.Quantile(1e-9)), FormatDouble(d.Quantile(1 - 1e-9))};
}

// A probe's value of an input that is not varied: the median, or the first choice.
std::string MedianValue(const Distribution& d) {
  return d.is_choice() ? d.choices().front() : FormatDouble(d.Quantile(0.5));
}

// Why `values` (one per uncertain input) give parameters the model refuses,
// or "" when they are valid for every controller of the study.
std::string ProbeFault(const Study& study, const std::vector<std::string>& values) {
  Params probe = study.base;
  try {
    for (size_t i = 0; i < values.size(); ++i) SetOption(probe, study.inputs[i].option, values[i]);
    for (ControllerType c : study.mc.controllers) WithController(probe, c).Validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string InputText(const UncertainInput& input) {
  return "uncertain." + input.option + " = " + input.distribution.ToString();
}

// Where the distributions' ranges reach parameters the model refuses: those
// runs will be recorded as faults (status invalid_parameters). Every input is
// drawn, so a probe sets all of them: each input at each of its probe values
// with the others at their medians, then each pair of inputs at each pair of
// their probe values (rules between two options, such as mu_s >= mu_k, fail
// only at a corner of the pair). One warning per input or pair.
std::vector<std::string> RangeWarnings(const Study& study) {
  const size_t k = study.inputs.size();
  std::vector<std::string> median(k);
  for (size_t i = 0; i < k; ++i) median[i] = MedianValue(study.inputs[i].distribution);
  std::vector<std::string> warnings;
  std::vector<bool> warned(k, false);
  const std::string consequence = "; such runs are recorded as faults with status invalid_parameters";
  if (k == 0) return warnings;
  if (const std::string fault = ProbeFault(study, median); !fault.empty()) {
    warnings.push_back("the uncertain inputs at their medians (" + study.inputs.front().source + " ...) give invalid " +
                       "parameters (" + fault + ")" + consequence);
    return warnings;
  }
  for (size_t i = 0; i < k; ++i) {
    for (const std::string& value : ProbeValues(study.inputs[i].distribution)) {
      std::vector<std::string> values = median;
      values[i] = value;
      const std::string fault = ProbeFault(study, values);
      if (fault.empty()) continue;
      warnings.push_back(study.inputs[i].source + ": " + InputText(study.inputs[i]) + " reaches invalid parameters (" +
                         fault + ")" + consequence);
      warned[i] = true;
      break;
    }
  }
  // The fault at the first corner of inputs i and j that has one, or "".
  auto corner_fault = [&](size_t i, size_t j) {
    for (const std::string& a : ProbeValues(study.inputs[i].distribution))
      for (const std::string& b : ProbeValues(study.inputs[j].distribution)) {
        std::vector<std::string> values = median;
        values[i] = a;
        values[j] = b;
        if (std::string fault = ProbeFault(study, values); !fault.empty()) return fault;
      }
    return std::string();
  };
  for (size_t i = 0; i < k; ++i) {
    for (size_t j = i + 1; j < k && !warned[i]; ++j) {
      if (warned[j]) continue;
      const std::string fault = corner_fault(i, j);
      if (fault.empty()) continue;
      warnings.push_back(study.inputs[i].source + ": " + InputText(study.inputs[i]) + " together with " +
                         InputText(study.inputs[j]) + " (" + study.inputs[j].source +
                         ") reaches invalid parameters (" + fault + ")" + consequence);
      warned[i] = warned[j] = true;
    }
  }
  return warnings;
}

}  // namespace

namespace {
constexpr const char* kRetiredLossKey = "mc.lost_control_deg";
}  // namespace

std::vector<std::string> StudyInput::RetiredKeys::Keys() const { return {kRetiredLossKey}; }
bool StudyInput::RetiredKeys::Takes(const std::string& key) const { return key == kRetiredLossKey; }
void StudyInput::RetiredKeys::Apply(const config::Setting& setting) {
  throw std::invalid_argument(setting.key +
                              " is no longer an option: a run lost control when its tracking error |phi - phi_d| "
                              "stays above mc.loss_band_deg [deg] (default 5) over its last mc.loss_window [s] "
                              "(default 2), a sustained departure (docs/model.md section 11); a large error that "
                              "recovers is not a loss of control");
}

StudyInput::StudyInput()
    : model(ModelOptions(), base), options(McTable(), mc), uncertain("uncertain.", ModelOptionNames()) {
  base.sim.method = kEnsembleMethod;
}

namespace {

// A study with requirements gets the loss-of-control rule among them, as
// kept_control (LossOfControlRequirement), last; the name is reserved.
// @throws UsageError naming where the study defines kept_control itself.
void AddKeptControl(Study& study) {
  if (study.requirements.empty()) return;
  for (const requirements::StudyRequirement& r : study.requirements)
    if (r.name() == kKeptControl)
      throw UsageError(r.source + ": requirements." + kKeptControl + ": the name is reserved: a study with "
                       "requirements has " + kKeptControl + ", the loss-of-control rule written as a formula from "
                       "mc.loss_window and mc.loss_band_deg (docs/model.md section 12); set those two, or give this "
                       "requirement another name");
  study.requirements.push_back(LossOfControlRequirement(study));
  // The window's start is fixed from the nominal grid (Params::GridIntervals, GridStep), so only the
  // inputs of that grid can move a run's end away from it.
  for (const UncertainInput& input : study.inputs)
    if (input.option == "sim.t_end" || input.option == "sim.output_dt" || input.option == "controller.sample_time")
      study.warnings.push_back(input.source + ": " + kKeptControl + " counts its window from the end of the nominal "
                               "run (sim.t_end and the grid step as in the study); with uncertain." + input.option +
                               " a run may end elsewhere, and rho_" + kKeptControl +
                               " < 0 need not be lost_control = 1 on it");
}

}  // namespace

Study MakeStudy(const config::Settings& settings, const StudyInput& input, bool origin_from_study_file) {
  Study study;
  study.base = input.base;
  study.mc = input.mc;
  study.study_file = settings.study_file;
  if (origin_from_study_file && !settings.Find("mc.origin")) study.mc.origin = settings.study_file;
  settings.Check([&] {
    study.mc.Validate();
    RefuseSensitivity(study.base, "a study (tra montecarlo, tra worstcase)");
  });
  if (settings.ini) {
    const auto it = settings.ini->section_notes.find("uncertain");
    if (it != settings.ini->section_notes.end()) study.uncertain_note = Join(it->second, "\n");
  }
  for (const config::Setting& s : input.uncertain.settings()) {
    if (Trim(s.value) == "none") continue;  // removed from the command line
    study.inputs.push_back(MakeInput(s, input.uncertain.prefix(), study.base));
  }
  study.requirements = input.requirements.requirements();
  AddKeptControl(study);
  CheckNominal(study);
  CheckEstimator(study);
  AsUsage("", [&] {
    return study.mc.sensitivity == Sensitivity::kSobol ? StudySampler(study)
                                                         : Sampler(study.mc.sampling, study.mc.seed, 1, study.inputs.size());
  });
  if (study.mc.shards > ShardUnits(study)) {
    const bool sobol = study.mc.sensitivity == Sensitivity::kSobol;
    throw UsageError("mc.shard=" + McTable().Find("mc.shard")->get(study.mc) + ": N must not exceed the " +
                     (sobol ? "base rows (" : "runs (") + std::to_string(ShardUnits(study)) +
                     (sobol ? " of k + 2 runs each, which a shard never splits)" : ")") + ", else a shard is empty");
  }
  for (std::string& w : RangeWarnings(study)) study.warnings.push_back(std::move(w));
  return study;
}

Study ReadStudy(const std::string& path) {
  StudyInput input;
  config::Settings settings;
  settings.study_file = path;
  settings.Load(input.groups());
  return MakeStudy(settings, input);
}

std::string StudyIni(const Study& study) {
  std::ostringstream os;
  os << "# A tra montecarlo study, resolved: every model option as used, the [mc] settings\n"
     << "# (mc.threads is not part of the result) and the [uncertain] inputs.\n"
     << "# `tra montecarlo THIS_FILE --out DIR` runs it again with the same results.\n\n";
  Params base = study.base;
  base.sim.lanes = SimParams{}.lanes;  // as mc.threads: not part of the result
  os << ToIni(base) << "\n" << McTable().Ini(study.mc) << "\n[uncertain]\n";
  if (!study.uncertain_note.empty()) os << Commented(study.uncertain_note) << "\n";
  for (const auto& input : study.inputs) os << Commented(input.note) << input.option << " = " << input.distribution.ToString() << "\n";
  // kept_control is not written: the study adds it again from mc.loss_window and mc.loss_band_deg.
  requirements::StudyRequirements own = study.requirements;
  own.erase(std::remove_if(own.begin(), own.end(), [](const auto& r) { return r.name() == kKeptControl; }), own.end());
  if (!own.empty()) os << "\n" << requirements::RequirementsIni(own);
  return os.str();
}

std::uint64_t StudyNoiseSeed(const Study& study, std::uint64_t run) {
  const bool saltelli = study.mc.sensitivity == Sensitivity::kSobol;
  return RunNoiseSeed(study.mc.seed, saltelli ? run / (study.inputs.size() + 2) : run);
}

Params SampleParams(const Study& study, const Sampler& sampler, std::uint64_t run, std::vector<std::string>& texts) {
  Params p = study.base;
  p.sensor.seed = StudyNoiseSeed(study, run);
  texts.resize(study.inputs.size());
  double u_stack[16];
  std::vector<double> u_heap;
  double* u = u_stack;
  if (study.inputs.size() > 16) {
    u_heap.resize(study.inputs.size());
    u = u_heap.data();
  }
  sampler.Point(run, u);
  for (size_t j = 0; j < study.inputs.size(); ++j) {
    const UncertainInput& input = study.inputs[j];
    const Distribution& d = input.distribution;
    texts[j] = d.is_choice() ? d.choices()[d.ChoiceIndex(u[j])] : FormatDouble(d.Quantile(u[j]));
    SetOption(p, input.option, texts[j]);
  }
  return p;
}

std::string StudyHash(const Study& study) {
  std::ostringstream os;
  Params base = study.base;
  base.sim.lanes = SimParams{}.lanes;  // the lanes change no result: a study is the same with any
  os << ToIni(base) << "\n[mc]\n";
  for (const char* key : {"mc.controllers", "mc.fail_if", "mc.loss_window", "mc.loss_band_deg"})
    os << std::string(key).substr(3) << " = " << McTable().Find(key)->get(study.mc) << "\n";
  os << "\n[uncertain]\n";
  for (const auto& input : study.inputs) os << input.option << " = " << input.distribution.ToString() << "\n";
  if (!study.requirements.empty()) os << "\n[requirements]\n";
  for (const auto& r : study.requirements) os << r.name() << " = " << r.text << "\n";
  const std::string text = os.str();
  return Hex64(Fnv1a(text.data(), text.size()));
}

Sampler StudySampler(const Study& study) {
  return Sampler(study.mc.sampling, study.mc.seed, study.mc.runs, study.inputs.size(),
                 study.mc.sensitivity == Sensitivity::kSobol ? Design::kSaltelli : Design::kPlain);
}

std::uint64_t SobolBaseSamples(const Study& study) {
  return study.mc.sensitivity == Sensitivity::kSobol ? study.mc.runs / (study.inputs.size() + 2) : 0;
}

std::uint64_t ShardUnits(const Study& study) {
  return study.mc.sensitivity == Sensitivity::kSobol ? SobolBaseSamples(study) : study.mc.runs;
}

RunRange ShardRange(const Study& study, std::uint64_t k, std::uint64_t n) {
  const std::uint64_t units = ShardUnits(study);
  const std::uint64_t per_unit = study.mc.sensitivity == Sensitivity::kSobol ? study.inputs.size() + 2 : 1;
  // floor(j M / N) = j q + floor(j r / N) with M = q N + r, without overflow (j, r < N <= kMaxShards).
  const std::uint64_t q = units / n, r = units % n;
  auto bound = [&](std::uint64_t j) { return (j * q + j * r / n) * per_unit; };
  return {bound(k - 1), bound(k)};
}

RunRange ShardRange(const Study& study) {
  if (study.mc.shards == 0) return {0, study.mc.runs};
  return ShardRange(study, study.mc.shard, study.mc.shards);
}

Params WithController(const Params& run_params, ControllerType controller) {
  Params p = run_params;
  p.controller.type = controller;
  return p;
}

}  // namespace tra::montecarlo
