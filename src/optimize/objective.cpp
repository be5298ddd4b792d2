#include "optimize/objective.hpp"

#include "optimize/margins.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <memory>

#include "base/bytes.hpp"
#include "base/errors.hpp"
#include "base/parallel.hpp"
#include "model/options.hpp"
#include "parallel/comm.hpp"
#include "montecarlo/run.hpp"
#include "sim/sensitivity.hpp"
#include "sim/simulator.hpp"

namespace tra::optimize {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool FiniteMetrics(const Metrics& m) {
  return std::isfinite(m.rmse_rad) && std::isfinite(m.effort) && std::isfinite(m.tv_u) && std::isfinite(m.max_abs_u) &&
         std::isfinite(m.saturated_fraction);
}

double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

// An optional number as a flag and its value (0 when unset).
void PutOptional(std::string& bytes, const std::optional<double>& v) {
  PutU64(bytes, v.has_value());
  PutF64(bytes, v.value_or(0));
}

std::optional<double> TakeOptional(const std::string& bytes, size_t& at) {
  const bool has = GetU64(bytes, at) != 0;
  const double v = GetF64(bytes, at);
  return has ? std::optional<double>(v) : std::nullopt;
}

}  // namespace

void AppendOutcome(std::string& bytes, const SampleOutcome& o) {
  PutU64(bytes, static_cast<std::uint64_t>(o.status));
  PutString(bytes, o.message);
  const Metrics& m = o.metrics;
  for (double v : {m.rmse_rad, m.rmse_deg, m.effort, m.tv_u, m.max_abs_u, m.saturated_fraction}) PutF64(bytes, v);
  PutOptional(bytes, m.overshoot_pct);
  PutOptional(bytes, m.settling_time);
  PutOptional(bytes, m.settled ? std::optional<double>(*m.settled ? 1.0 : 0.0) : std::nullopt);
  PutU64(bytes, o.requirement_failed);
  PutU64(bytes, o.robustness.size());
  for (double rho : o.robustness) PutF64(bytes, rho);
}

SampleOutcome ReadOutcome(const std::string& bytes, size_t& at) {
  SampleOutcome o;
  o.status = static_cast<Status>(GetU64(bytes, at));
  o.message = GetString(bytes, at);
  Metrics& m = o.metrics;
  for (double* v : {&m.rmse_rad, &m.rmse_deg, &m.effort, &m.tv_u, &m.max_abs_u, &m.saturated_fraction})
    *v = GetF64(bytes, at);
  m.overshoot_pct = TakeOptional(bytes, at);
  m.settling_time = TakeOptional(bytes, at);
  if (const auto settled = TakeOptional(bytes, at)) m.settled = *settled != 0;
  o.requirement_failed = GetU64(bytes, at) != 0;
  o.robustness.resize(static_cast<size_t>(GetU64(bytes, at)));
  for (double& rho : o.robustness) rho = GetF64(bytes, at);
  return o;
}

namespace {

void PutNumbers(std::string& bytes, const std::vector<double>& v) {
  PutU64(bytes, v.size());
  for (double x : v) PutF64(bytes, x);
}

// A count of entries that follow, each at least `least` bytes long.
size_t TakeCount(const std::string& bytes, size_t& at, size_t least) {
  const std::uint64_t n = GetU64(bytes, at);
  if (n > (bytes.size() - at) / least) throw std::runtime_error("truncated record");
  return static_cast<size_t>(n);
}

std::vector<double> TakeNumbers(const std::string& bytes, size_t& at) {
  std::vector<double> v(TakeCount(bytes, at, 8));
  for (double& x : v) x = GetF64(bytes, at);
  return v;
}

}  // namespace

void AppendSensitivity(std::string& bytes, const Sensitivity& s) {
  PutU64(bytes, s.options.size());
  for (const std::string& o : s.options) PutString(bytes, o);
  PutF64(bytes, s.obstruction.t);
  PutString(bytes, s.obstruction.kind);
  PutString(bytes, s.obstruction.reason);
  PutU64(bytes, s.gradient.size());
  for (const auto& [metric, d] : s.gradient) {
    PutString(bytes, metric);
    PutNumbers(bytes, d);
  }
  PutU64(bytes, s.metric_status.size());
  for (const auto& [metric, why] : s.metric_status) {
    PutString(bytes, metric);
    PutString(bytes, why);
  }
  PutU64(bytes, s.event_time.size());
  for (const Sensitivity::EventDerivative& e : s.event_time) {
    PutF64(bytes, e.t);
    PutString(bytes, e.kind);
    PutNumbers(bytes, e.dt);
  }
  PutU64(bytes, s.plain_values ? 1 : 0);
}

Sensitivity ReadSensitivity(const std::string& bytes, size_t& at) {
  Sensitivity s;
  s.options.resize(TakeCount(bytes, at, 8));
  for (std::string& o : s.options) o = GetString(bytes, at);
  s.obstruction.t = GetF64(bytes, at);
  s.obstruction.kind = GetString(bytes, at);
  s.obstruction.reason = GetString(bytes, at);
  for (size_t k = TakeCount(bytes, at, 16); k > 0; --k) {
    std::string metric = GetString(bytes, at);
    s.gradient[std::move(metric)] = TakeNumbers(bytes, at);
  }
  for (size_t k = TakeCount(bytes, at, 16); k > 0; --k) {
    std::string metric = GetString(bytes, at);
    s.metric_status[std::move(metric)] = GetString(bytes, at);
  }
  s.event_time.resize(TakeCount(bytes, at, 24));
  for (Sensitivity::EventDerivative& e : s.event_time) {
    e.t = GetF64(bytes, at);
    e.kind = GetString(bytes, at);
    e.dt = TakeNumbers(bytes, at);
  }
  s.plain_values = GetU64(bytes, at) != 0;
  return s;
}

namespace {

// Rank r's share of n samples: [n r / size, n (r + 1) / size).
long ShareBegin(long n, int rank, int size) { return n * rank / size; }

// Every rank's share of the n samples on every rank, in index order: put(i, bytes) appends sample i of this
// rank's share, take(i, bytes, at) reads sample i of rank r's share from r's bytes.
template <class Put, class Take>
void GatherShares(parallel::Comm& comm, long n, const Put& put, const Take& take) {
  std::string mine;
  for (long i = ShareBegin(n, comm.rank(), comm.size()); i < ShareBegin(n, comm.rank() + 1, comm.size()); ++i)
    put(i, mine);
  const std::vector<std::string> all = comm.AllGather(mine);
  for (int r = 0; r < comm.size(); ++r) {
    size_t at = 0;
    for (long i = ShareBegin(n, r, comm.size()); i < ShareBegin(n, r + 1, comm.size()); ++i)
      take(i, all[static_cast<size_t>(r)], at);
  }
}

// The Monte Carlo study of each scenario: its nominal parameters, the
// uncertain inputs, the tuned controller alone, the requirements.
std::vector<montecarlo::Study> RobustStudies(const Problem& problem) {
  std::vector<montecarlo::Study> out;
  for (const auto& sc : problem.scenarios) {
    montecarlo::Study st;
    st.base = sc.params;
    st.inputs = problem.robust->inputs;
    st.mc.controllers = {problem.controller};
    st.mc.fail_if = problem.robust->fail_if;
    st.requirements = problem.requirements;
    out.push_back(std::move(st));
  }
  return out;
}

Metrics FromMonteCarlo(const montecarlo::Outcome& o) {
  Metrics m;
  m.rmse_rad = o.metrics[montecarlo::kRmseRad];
  m.rmse_deg = o.metrics[montecarlo::kRmseDeg];
  m.effort = o.metrics[montecarlo::kEffort];
  m.tv_u = o.metrics[montecarlo::kTvU];
  m.max_abs_u = o.metrics[montecarlo::kMaxAbsU];
  m.saturated_fraction = o.metrics[montecarlo::kSaturatedFraction];
  const double overshoot = o.metrics[montecarlo::kOvershootPct];
  if (std::isfinite(overshoot)) m.overshoot_pct = overshoot;
  const double settling = o.metrics[montecarlo::kSettlingTime];
  if (std::isfinite(settling)) m.settling_time = settling;
  if (m.overshoot_pct) m.settled = std::isfinite(settling);  // a constant reference: empty = never settled
  return m;
}

// The robust samples' studies and sampler: sample i is the Monte Carlo sample DrawOf(i) of its scenario
// (the same sampler for every candidate), noise seed k through the study's mc.seed.
class RobustRunner {
 public:
  explicit RobustRunner(const Problem& problem)
      : problem_(problem),
        studies_(RobustStudies(problem)),
        sampler_(problem.robust->sampling, problem.robust->seed,
                 static_cast<std::uint64_t>(problem.draw_offset + problem.draws), problem.robust->inputs.size()) {}

  /// Sample `sample` of gains x on `simulator`; with `differentiate`, the run with its derivatives.
  SampleOutcome Run(const std::vector<double>& x, long sample, Simulator& simulator,
                    montecarlo::Differentiation* differentiate = nullptr) const {
    const montecarlo::Study st = StudyOf(x, sample);
    return OutcomeOf(st, montecarlo::SimulateSample(st, sampler_, static_cast<std::uint64_t>(problem_.DrawOf(sample)),
                                                    simulator, {}, nullptr, nullptr, differentiate));
  }

  /// Samples [begin, end) of gains x into out[0 ..), their runs in `lanes` on `simulator`.
  void RunMany(const std::vector<double>& x, long begin, long end, Simulator& simulator, int lanes,
               SampleOutcome* out) const {
    std::vector<montecarlo::Study> studies;
    studies.reserve(static_cast<size_t>(end - begin));
    std::vector<montecarlo::StudySample> samples;
    for (long s = begin; s < end; ++s) studies.push_back(StudyOf(x, s));
    for (long s = begin; s < end; ++s)
      samples.push_back({&studies[static_cast<size_t>(s - begin)], &sampler_, static_cast<std::uint64_t>(problem_.DrawOf(s))});
    const std::vector<montecarlo::RunRecord> records = montecarlo::SimulateSamples(samples, simulator, {}, lanes);
    for (size_t i = 0; i < records.size(); ++i) out[i] = OutcomeOf(studies[i], records[i]);
  }

 private:
  // The study of sample `sample` with gains x: its scenario's, noise seed k through mc.seed.
  montecarlo::Study StudyOf(const std::vector<double>& x, long sample) const {
    const Problem& p = problem_;
    montecarlo::Study st = studies_[static_cast<size_t>(p.ScenarioOf(sample))];
    for (size_t i = 0; i < p.gains.size(); ++i) SetGain(*p.gains[i], st.base.controller, x[i]);
    st.mc.seed = p.robust->seed + p.seed_offset + static_cast<std::uint64_t>(sample % p.seeds);
    return st;
  }

  static SampleOutcome OutcomeOf(const montecarlo::Study& st, const montecarlo::RunRecord& rec) {
    SampleOutcome out;
    const montecarlo::Outcome& o = rec.outcomes.front();
    out.status = o.status;
    out.message = o.message;
    out.metrics = FromMonteCarlo(o);
    if (out.ok() && !FiniteMetrics(out.metrics)) {
      out.status = Status::kNonFiniteMetric;
      out.message = "a metric is not finite";
    }
    out.requirement_failed = montecarlo::FailureBits(st, o) != 0;
    out.robustness = o.robustness;
    return out;
  }

  const Problem& problem_;
  std::vector<montecarlo::Study> studies_;
  montecarlo::Sampler sampler_;
};

}  // namespace

// The robust samples as a SampleFunction that Objective recognises (std::function::target): it runs groups of
// samples in the lanes of sim.lanes.
struct RobustSampleFunction {
  std::shared_ptr<std::vector<Simulator>> simulators;
  std::shared_ptr<const RobustRunner> runner;
  int lanes = 1;
  SampleOutcome operator()(const std::vector<double>& x, long sample, int worker) const {
    return runner->Run(x, sample, (*simulators)[static_cast<size_t>(worker)]);
  }
  void Group(const std::vector<double>& x, long begin, long end, int worker, SampleOutcome* out) const {
    runner->RunMany(x, begin, end, (*simulators)[static_cast<size_t>(worker)], lanes, out);
  }
};

namespace {

SampleFunction RobustSamples(const Problem& problem, int threads) {
  RobustSampleFunction f;
  f.simulators = std::make_shared<std::vector<Simulator>>(static_cast<size_t>(ResolveThreads(threads)));
  f.runner = std::make_shared<const RobustRunner>(problem);
  f.lanes = problem.scenarios.empty() ? 1 : ResolveLanes(problem.scenarios.front().params.sim.lanes);
  return f;
}

}  // namespace

namespace {

// A sample's outcome from its simulation: the run's status, or non_finite_metric.
SampleOutcome OutcomeOf(const SimResult& r) {
  SampleOutcome out;
  out.metrics = r.metrics;
  if (!r.ok()) {
    out.status = r.status;
    out.message = r.message;
  } else if (!FiniteMetrics(r.metrics)) {
    out.status = Status::kNonFiniteMetric;
    out.message = "a metric is not finite";
  } else {
    out.status = Status::kOk;
  }
  return out;
}

}  // namespace

SampleFunction SimulationSamples(const Problem& problem, int threads) {
  if (problem.robust) return RobustSamples(problem, threads);
  const size_t workers = static_cast<size_t>(ResolveThreads(threads));
  auto simulators = std::make_shared<std::vector<Simulator>>(workers);
  // The requirements' robustness from the run's own grid rows (no extra run), one recorder per worker.
  auto recorders = std::make_shared<std::vector<requirements::SignalRecorder>>(workers);
  const Problem* p = &problem;
  return [p, simulators, recorders](const std::vector<double>& x, long sample, int worker) {
    SampleOutcome out;
    try {
      const Params params = p->SampleParams(sample, x);
      const Scenario& scenario = p->scenarios[static_cast<size_t>(p->ScenarioOf(sample))];
      SimResult run;
      std::vector<double> rho =
          requirements::RunRobustness(params, p->requirements, (*simulators)[static_cast<size_t>(worker)],
                                      scenario.noise.get(), (*recorders)[static_cast<size_t>(worker)], run);
      out = OutcomeOf(run);
      out.robustness = std::move(rho);
    } catch (const std::invalid_argument& e) {
      out.status = Status::kInvalidParameters;
      out.message = e.what();
    } catch (const std::exception& e) {
      out.status = Status::kError;
      out.message = e.what();
    }
    return out;
  };
}

ObjectiveSpec MakeObjectiveSpec(const OptimizeOptions& o, const Problem& problem) {
  ObjectiveSpec spec;
  spec.w_rmse = o.w_rmse;
  spec.w_effort = o.w_effort;
  spec.w_tv = o.w_tv;
  spec.statistic = o.statistic;
  spec.std_k = o.std_k;
  spec.quantile_q = o.quantile_q;
  spec.normalize = o.normalize;
  spec.constraint_tol = o.constraint_tol;
  spec.penalty = o.penalty;
  using Kind = ConstraintSpec::Kind;
  auto per_scenario = [&](Kind kind, double limit, double unit, const char* what) {
    bool any = false;
    for (size_t s = 0; s < problem.scenarios.size(); ++s) {
      if (kind == Kind::kOvershoot && problem.scenarios[s].params.reference.type != ReferenceType::kConstant) continue;
      any = true;
      spec.constraints.push_back({kind, static_cast<long>(s), limit, std::max(limit, unit),
                                  std::string(what) + "[" + problem.scenarios[s].name + "]"});
    }
    return any;
  };
  if (o.max_overshoot_pct && !per_scenario(Kind::kOvershoot, *o.max_overshoot_pct, 1.0, "max_overshoot_pct"))
    throw std::invalid_argument(
        "optimize.max_overshoot_pct: no scenario has a constant reference, where overshoot is defined");
  if (o.max_saturated_fraction) per_scenario(Kind::kSaturated, *o.max_saturated_fraction, 0.01, "max_saturated_fraction");
  if (o.max_abs_u) per_scenario(Kind::kAbsU, *o.max_abs_u, 0.0, "max_abs_u");
  if (o.max_tv_u) per_scenario(Kind::kTvU, *o.max_tv_u, 1.0, "max_tv_u");
  if (o.min_gain_margin_db) per_scenario(Kind::kGainMargin, *o.min_gain_margin_db, 1.0, "min_gain_margin_db");
  if (o.min_phase_margin_deg) per_scenario(Kind::kPhaseMargin, *o.min_phase_margin_deg, 1.0, "min_phase_margin_deg");
  if (o.max_mean_effort)
    spec.constraints.push_back({Kind::kMeanEffort, -1, *o.max_mean_effort, *o.max_mean_effort, "max_mean_effort"});
  if (o.max_fail_probability)
    spec.constraints.push_back({Kind::kFailProbability, -1, *o.max_fail_probability,
                                std::max(*o.max_fail_probability, 0.01), "max_fail_probability"});
  auto requirement = [&](Kind kind, const std::string& key, const std::string& name, double limit) {
    for (size_t r = 0; r < problem.requirements.size(); ++r)
      if (problem.requirements[r].name() == name) {
        spec.constraints.push_back({kind, -1, limit, 1.0, key + "[" + name + "]", static_cast<long>(r)});
        return;
      }
    throw std::invalid_argument("optimize." + key + "." + name + ": the problem does not simulate requirement " +
                                name);
  };
  for (const auto& [name, p] : o.max_violation) requirement(Kind::kMaxViolation, "max_violation", name, p);
  for (const auto& [name, r] : o.min_robustness) requirement(Kind::kMinRobustness, "min_robustness", name, r);
  return spec;
}

double RequirementConstraintValue(const ConstraintSpec& c, const std::vector<SampleOutcome>& samples) {
  const size_t r = static_cast<size_t>(c.requirement);
  auto rho = [r](const SampleOutcome& o) { return o.ok() && r < o.robustness.size() ? o.robustness[r] : kNaN; };
  if (c.kind == ConstraintSpec::Kind::kMaxViolation) {
    long violated = 0;
    for (const auto& o : samples) violated += !(rho(o) >= 0);  // rho < 0, or NaN: the run did not complete
    return static_cast<double>(violated) / static_cast<double>(samples.size());
  }
  double least = std::numeric_limits<double>::infinity();
  for (const auto& o : samples) {
    const double v = rho(o);
    if (std::isnan(v)) return kNaN;
    least = std::min(least, v);
  }
  return least;
}

bool RequirementConstraintHolds(const ConstraintSpec& c, double value) {
  return c.kind == ConstraintSpec::Kind::kMaxViolation ? value <= c.limit : value >= c.limit;
}

double Evaluation::MaxViolation() const {
  double v = 0;
  for (double c : constraints) v = std::max(v, c);
  return v;
}

Objective::Objective(const Problem& problem, ObjectiveSpec spec, SampleFunction samples, int threads)
    : problem_(problem), spec_(std::move(spec)), samples_(std::move(samples)), threads_(ResolveThreads(threads)) {
  const RobustSampleFunction* robust = samples_.target<RobustSampleFunction>();
  if (robust && robust->lanes > 1) groups_ = robust;
}

std::vector<SampleOutcome> Objective::Simulate(const std::vector<double>& x, bool check_bounds) const {
  std::vector<SampleOutcome> out(static_cast<size_t>(problem_.samples()));
  if (x.size() != problem_.gains.size()) throw std::invalid_argument("Objective: wrong number of gains");
  bool inside = true;
  for (size_t i = 0; check_bounds && inside && i < x.size(); ++i)
    inside = std::isfinite(x[i]) && x[i] >= problem_.lower[i] && x[i] <= problem_.upper[i];
  if (!inside) {
    for (auto& o : out) {
      o.status = Status::kOutOfBounds;
      o.message = "the optimiser asked for a point outside the bounds";
    }
    return out;
  }
  parallel::Comm& comm = parallel::Comm::World();
  const long n = problem_.samples();
  const long begin = ShareBegin(n, comm.rank(), comm.size()), end = ShareBegin(n, comm.rank() + 1, comm.size());
  if (groups_) {
    // The samples in groups whose runs share one thread's lanes.
    const long size = static_cast<long>(
        montecarlo::SamplesPerItem(groups_->lanes, static_cast<size_t>(end - begin), static_cast<size_t>(threads_)));
    ParallelFor((end - begin + size - 1) / size, threads_, [&](long g, int worker) {
      const long b = begin + g * size, e = std::min(end, b + size);
      groups_->Group(x, b, e, worker, &out[static_cast<size_t>(b)]);
    });
  } else {
    ParallelFor(end - begin, threads_,
                [&](long i, int worker) { out[static_cast<size_t>(begin + i)] = samples_(x, begin + i, worker); });
  }
  if (!comm.distributed()) return out;
  // Every rank gets every sample in index order, so every rank assembles the same J.
  GatherShares(
      comm, n, [&](long i, std::string& bytes) { AppendOutcome(bytes, out[static_cast<size_t>(i)]); },
      [&](long i, const std::string& bytes, size_t& at) { out[static_cast<size_t>(i)] = ReadOutcome(bytes, at); });
  return out;
}

Evaluation Objective::EvaluateStart() {
  std::vector<SampleOutcome> samples = Simulate(problem_.start);
  for (long i = 0; i < problem_.samples(); ++i) {
    const SampleOutcome& o = samples[static_cast<size_t>(i)];
    if (!o.ok())
      throw StartFailure("the start gains fail in scenario " +
                         problem_.scenarios[static_cast<size_t>(problem_.ScenarioOf(i))].name + " (seed " +
                         std::to_string(problem_.SeedOf(i)) + "): " + StatusName(o.status) + ": " + o.message +
                         "; J is normalised by the start's metrics, so the start must run");
  }
  const size_t n_scen = problem_.scenarios.size();
  Normalizers n;
  n.rmse.assign(n_scen, 0);
  n.effort.assign(n_scen, 0);
  n.tv.assign(n_scen, 0);
  auto scenario_mean = [&](size_t s, double Metrics::*field) {
    double sum = 0;
    const long per = problem_.PerScenario();
    for (long k = 0; k < per; ++k) sum += samples[static_cast<size_t>(static_cast<long>(s) * per + k)].metrics.*field;
    return sum / static_cast<double>(per);
  };
  for (size_t s = 0; s < n_scen; ++s) {
    n.rmse[s] = scenario_mean(s, &Metrics::rmse_rad);
    n.effort[s] = scenario_mean(s, &Metrics::effort);
    n.tv[s] = scenario_mean(s, &Metrics::tv_u);
  }
  if (spec_.normalize == Normalization::kSet) {
    for (auto* v : {&n.rmse, &n.effort, &n.tv}) v->assign(n_scen, Mean(*v));
  }
  const std::tuple<const char*, double, std::vector<double>*, const char*> terms[] = {
      {"optimize.w_rmse", spec_.w_rmse, &n.rmse, "rmse_rad"},
      {"optimize.w_effort", spec_.w_effort, &n.effort, "effort"},
      {"optimize.w_tv", spec_.w_tv, &n.tv, "tv_u"}};
  for (const auto& [name, w, v, metric] : terms)
    for (size_t s = 0; s < n_scen; ++s)
      if (w > 0 && !((*v)[s] > 0))
        throw UsageError(std::string(name) + " = " + FormatDouble(w) + " weighs " + metric +
                                    ", but the start's " + metric + " is 0 in scenario " + problem_.scenarios[s].name +
                                    ": the term cannot be normalised (set its weight to 0)");
  normalizers_ = n;
  normalized_ = true;
  Evaluation e = Assemble(problem_.start, std::move(samples));
  e.phase = "start";
  return e;
}

Evaluation Objective::Evaluate(const std::vector<double>& x, bool check_bounds) const {
  if (!normalized_) throw std::logic_error("Objective::Evaluate before EvaluateStart");
  return Assemble(x, Simulate(x, check_bounds));
}

namespace {

// The statistic of the per-sample costs.
double Combine(const ObjectiveSpec& spec, std::vector<double> costs) {
  const double mean = Mean(costs);
  switch (spec.statistic) {
    case Statistic::kMean: return mean;
    case Statistic::kMeanStd: {
      double ss = 0;
      for (double c : costs) ss += (c - mean) * (c - mean);
      return mean + spec.std_k * std::sqrt(ss / static_cast<double>(costs.size()));
    }
    case Statistic::kWorst: return *std::max_element(costs.begin(), costs.end());
    case Statistic::kQuantile: return Quantile(std::move(costs), spec.quantile_q);
  }
  return mean;
}

// One constraint's scaled value over the samples (the penalty if a sample it needs failed).
double ConstraintValue(const ConstraintSpec& c, const Problem& problem, const std::vector<SampleOutcome>& samples,
                       double penalty, double tol) {
  using Kind = ConstraintSpec::Kind;
  double value = -std::numeric_limits<double>::infinity();
  bool failed = false;
  const long n = static_cast<long>(samples.size());
  if (c.kind == Kind::kMaxViolation) return (RequirementConstraintValue(c, samples) - c.limit) / c.scale;
  if (c.kind == Kind::kMinRobustness) {
    // + tol: the optimiser aims at least >= limit + tol, so that a point feasible within tol has least >= limit.
    const double least = RequirementConstraintValue(c, samples);
    return std::isnan(least) ? penalty : (c.limit - least) / c.scale + tol;
  }
  if (c.kind == Kind::kFailProbability) {
    long count = 0;
    for (const auto& o : samples) count += !o.ok() || o.requirement_failed;
    return (static_cast<double>(count) / static_cast<double>(n) - c.limit) / c.scale;
  }
  if (c.kind == Kind::kMeanEffort || c.kind == Kind::kMeanRmse || c.kind == Kind::kMeanTv) {
    double sum = 0;
    for (const auto& o : samples) {
      failed = failed || !o.ok();
      sum += c.kind == Kind::kMeanEffort ? o.metrics.effort
             : c.kind == Kind::kMeanTv   ? o.metrics.tv_u
                                         : o.metrics.rmse_rad;
    }
    value = sum / static_cast<double>(n);
  } else {
    const long per = problem.PerScenario();
    for (long k = 0; k < per; ++k) {
      const SampleOutcome& o = samples[static_cast<size_t>(c.scenario * per + k)];
      double v = kNaN;
      if (o.ok()) {
        v = c.kind == Kind::kAbsU        ? o.metrics.max_abs_u
            : c.kind == Kind::kTvU       ? o.metrics.tv_u
            : c.kind == Kind::kSaturated ? o.metrics.saturated_fraction
                                         : o.metrics.overshoot_pct.value_or(kNaN);
      }
      if (!std::isfinite(v)) failed = true;
      else value = std::max(value, v);
    }
  }
  return failed || !std::isfinite(value) ? penalty : (value - c.limit) / c.scale;
}

}  // namespace

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double h = q * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

std::vector<double> StatisticWeights(const ObjectiveSpec& spec, const std::vector<double>& costs, std::string& why) {
  const size_t n = costs.size();
  std::vector<double> w(n, 0.0);
  if (n == 0) return w;
  const double dn = static_cast<double>(n);
  if (spec.statistic == Statistic::kMean) {
    w.assign(n, 1.0 / dn);
    return w;
  }
  if (spec.statistic == Statistic::kMeanStd) {
    const double mean = Mean(costs);
    double ss = 0;
    for (double c : costs) ss += (c - mean) * (c - mean);
    const double sd = std::sqrt(ss / dn);
    if (!(sd > 0)) {
      why = "optimize.statistic = mean_std: the samples' costs are all equal, so their standard deviation has no "
            "derivative";
      return {};
    }
    for (size_t i = 0; i < n; ++i) w[i] = 1.0 / dn + spec.std_k * (costs[i] - mean) / (dn * sd);
    return w;
  }
  // A quantile (worst: the largest, q = 1) of the order statistics, type 7 as Quantile.
  const double q = spec.statistic == Statistic::kWorst ? 1.0 : spec.quantile_q;
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return costs[a] < costs[b]; });
  const double h = q * static_cast<double>(n - 1);
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, n - 1);
  const double f = h - static_cast<double>(lo);
  const std::pair<size_t, double> used[] = {{lo, 1.0 - f}, {hi, hi == lo ? 0.0 : f}};
  for (const auto& [k, weight] : used) {
    if (!(weight > 0)) continue;
    const double c = costs[order[k]];
    if ((k > 0 && !(costs[order[k - 1]] < c)) || (k + 1 < n && !(c < costs[order[k + 1]]))) {
      why = std::string("optimize.statistic = ") + (spec.statistic == Statistic::kWorst ? "worst" : "quantile") +
            ": two samples tie at the order statistic it takes (cost " + FormatDouble(c) +
            "), so J has no derivative there";
      return {};
    }
    w[order[k]] += weight;
  }
  return w;
}

namespace {

// d metric / d gains of one run, or null with the reason.
const std::vector<double>* MetricDerivative(const Sensitivity& s, const std::string& metric, std::string& why) {
  const auto it = s.gradient.find(metric);
  if (it != s.gradient.end()) return &it->second;
  const auto status = s.metric_status.find(metric);
  why = metric + ": " +
        (s.obstruction.found() ? s.Status() : status != s.metric_status.end() ? status->second : "no derivative");
  return nullptr;
}

// The metric a constraint bounds, as Sensitivity names it.
std::string ConstraintMetric(ConstraintSpec::Kind kind) {
  using Kind = ConstraintSpec::Kind;
  switch (kind) {
    case Kind::kOvershoot: return "overshoot_pct";
    case Kind::kSaturated: return "saturated_fraction";
    case Kind::kAbsU: return "max_abs_u";
    case Kind::kTvU:
    case Kind::kMeanTv: return "tv_u";
    case Kind::kMeanEffort: return "effort";
    case Kind::kMeanRmse: return "rmse_rad";
    default: return "";
  }
}

double ConstraintSampleValue(ConstraintSpec::Kind kind, const Metrics& m) {
  using Kind = ConstraintSpec::Kind;
  return kind == Kind::kAbsU        ? m.max_abs_u
         : kind == Kind::kTvU       ? m.tv_u
         : kind == Kind::kSaturated ? m.saturated_fraction
                                    : m.overshoot_pct.value_or(kNaN);
}

bool SameMetrics(const Metrics& a, const Metrics& b) {
  auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  return same(a.rmse_rad, b.rmse_rad) && same(a.effort, b.effort) && same(a.tv_u, b.tv_u) &&
         same(a.max_abs_u, b.max_abs_u) && same(a.saturated_fraction, b.saturated_fraction) &&
         a.overshoot_pct.has_value() == b.overshoot_pct.has_value() &&
         (!a.overshoot_pct || same(*a.overshoot_pct, *b.overshoot_pct));
}

}  // namespace

std::string Objective::WhyNoExactGradient() const {
  return exact_gradient_ ? std::string() : std::string("the samples are not the problem's simulations");
}

std::vector<double> Objective::CentralDifferences(const std::vector<double>& x, size_t j, double* step,
                                                  long* evaluations) const {
  const double h = 1e-6 * std::max(std::fabs(x[j]), 1e-3 * (problem_.upper[j] - problem_.lower[j]));
  if (step) *step = h;
  std::vector<double> lo = x, hi = x;
  lo[j] = std::max(problem_.lower[j], x[j] - h);
  hi[j] = std::min(problem_.upper[j], x[j] + h);
  std::vector<double> out(1 + spec_.constraints.size(), 0.0);
  if (evaluations) *evaluations = hi[j] > lo[j] ? 2 : 0;
  if (!(hi[j] > lo[j])) return out;
  const Evaluation up = Evaluate(hi), down = Evaluate(lo);
  const double dx = hi[j] - lo[j];
  out[0] = (up.J - down.J) / dx;
  for (size_t c = 0; c < spec_.constraints.size(); ++c) out[c + 1] = (up.constraints[c] - down.constraints[c]) / dx;
  return out;
}

double Objective::CentralDifference(const std::vector<double>& x, size_t j, double* step) const {
  return CentralDifferences(x, j, step).front();
}

GradientEvaluation Objective::EvaluateWithGradient(const std::vector<double>& x,
                                                   const std::vector<SampleOutcome>* known) const {
  GradientEvaluation out;
  const long n = problem_.samples();
  const size_t p = problem_.gains.size();
  const size_t m = spec_.constraints.size();
  out.constraint_gradients.assign(m, {});
  out.constraint_why.assign(m, "");
  out.why = WhyNoExactGradient();
  for (size_t i = 0; out.why.empty() && i < x.size(); ++i)
    if (!(x[i] >= problem_.lower[i] && x[i] <= problem_.upper[i])) out.why = "the point is outside the bounds";
  auto plain = [&]() {
    if (known) return Assemble(x, *known);
    out.simulations += n;
    return Evaluate(x);
  };
  if (!out.why.empty()) {
    out.at = plain();
    for (auto& w : out.constraint_why) w = out.why;
    return out;
  }
  std::vector<std::string> options;
  for (const GainSpec* g : problem_.gains) options.push_back("controller." + g->name);
  std::vector<SampleOutcome> outcomes(static_cast<size_t>(n));
  std::vector<Sensitivity> sens(static_cast<size_t>(n));
  std::vector<Simulator> simulators(static_cast<size_t>(ResolveThreads(threads_)));
  std::unique_ptr<const RobustRunner> robust;
  if (problem_.robust) robust = std::make_unique<const RobustRunner>(problem_);
  // This rank's share of the samples, as Simulate splits them.
  parallel::Comm& comm = parallel::Comm::World();
  const long begin = ShareBegin(n, comm.rank(), comm.size()), end = ShareBegin(n, comm.rank() + 1, comm.size());
  ParallelFor(end - begin, threads_, [&](long k, int worker) {
    const long i = begin + k;
    SampleOutcome& o = outcomes[static_cast<size_t>(i)];
    Simulator& simulator = simulators[static_cast<size_t>(worker)];
    if (robust) {
      montecarlo::Differentiation d;
      d.options = options;
      d.out = &sens[static_cast<size_t>(i)];
      o = robust->Run(x, i, simulator, &d);
      return;
    }
    try {
      const Params params = problem_.SampleParams(i, x);
      const Scenario& scenario = problem_.scenarios[static_cast<size_t>(problem_.ScenarioOf(i))];
      o = OutcomeOf(simulator.Differentiate(params, options, sens[static_cast<size_t>(i)], {}, {},
                                            scenario.noise.get()));
    } catch (const std::invalid_argument& e) {
      o.status = Status::kInvalidParameters;
      o.message = e.what();
    }
  });
  if (comm.distributed()) {
    // Every rank gets every sample's outcome and derivatives in index order, so every rank assembles the same
    // gradient and takes the same branches below.
    GatherShares(
        comm, n,
        [&](long i, std::string& bytes) {
          AppendOutcome(bytes, outcomes[static_cast<size_t>(i)]);
          AppendSensitivity(bytes, sens[static_cast<size_t>(i)]);
        },
        [&](long i, const std::string& bytes, size_t& at) {
          outcomes[static_cast<size_t>(i)] = ReadOutcome(bytes, at);
          sens[static_cast<size_t>(i)] = ReadSensitivity(bytes, at);
        });
  }
  // whether every run with derivatives has the plain run's values (Sensitivity::plain_values)
  bool plain_runs = true;
  for (const Sensitivity& s : sens) plain_runs = plain_runs && s.plain_values;
  out.differentiated = n;  // the job's runs with derivatives, over all ranks
  // J from the runs as the study integrates them: the known samples, else the runs with derivatives where
  // each has the plain run's values, else the plain runs.
  out.at = known || !plain_runs ? plain() : Assemble(x, outcomes);
  if (plain_runs && known) {
    for (long i = 0; i < n && out.why.empty(); ++i) {
      const SampleOutcome &a = outcomes[static_cast<size_t>(i)], &b = (*known)[static_cast<size_t>(i)];
      if (a.status != b.status || (a.ok() && !SameMetrics(a.metrics, b.metrics)))
        out.why = "sample " + std::to_string(i) + ": the run with derivatives differs from the plain run";
    }
    if (!out.why.empty()) {
      for (auto& w : out.constraint_why) w = out.why;
      return out;
    }
  }
  auto sample_name = [&](long i) {
    const size_t sc = static_cast<size_t>(problem_.ScenarioOf(i));
    return problem_.scenarios[sc].name + (problem_.robust ? " sample " + std::to_string(problem_.DrawOf(i)) : "") +
           " seed " + std::to_string(problem_.SeedOf(i));
  };
  // J: the statistic's weight of each sample's cost, and the cost's derivative where the weight is not 0.
  const std::vector<double> weights = StatisticWeights(spec_, out.at.costs, out.why);
  if (out.why.empty()) {
    out.gradient.assign(p, 0.0);
    for (long i = 0; i < n && out.why.empty(); ++i) {
      const SampleOutcome& o = outcomes[static_cast<size_t>(i)];
      const double wi = weights[static_cast<size_t>(i)];
      if (wi == 0 || !o.ok() || !(out.at.costs[static_cast<size_t>(i)] < spec_.penalty)) continue;  // a constant cost
      const Sensitivity& s = sens[static_cast<size_t>(i)];
      const size_t sc = static_cast<size_t>(problem_.ScenarioOf(i));
      const std::pair<const char*, double> terms[] = {{"rmse_rad", spec_.w_rmse / normalizers_.rmse[sc]},
                                                      {"effort", spec_.w_effort / normalizers_.effort[sc]},
                                                      {"tv_u", spec_.w_tv / normalizers_.tv[sc]}};
      for (const auto& [metric, weight] : terms) {
        if (!(weight > 0)) continue;
        std::string why;
        const std::vector<double>* d = MetricDerivative(s, metric, why);
        if (!d) {
          out.why = sample_name(i) + ": " + why;
          break;
        }
        for (size_t j = 0; j < p; ++j) out.gradient[j] += wi * weight * (*d)[j];
      }
    }
    out.ok = out.why.empty();
    if (!out.ok) out.gradient.clear();
  }
  // The constraints from the same runs.
  using Kind = ConstraintSpec::Kind;
  for (size_t c = 0; c < m; ++c) {
    const ConstraintSpec& spec = spec_.constraints[c];
    std::string& why = out.constraint_why[c];
    std::vector<double> g(p, 0.0);
    const std::string metric = ConstraintMetric(spec.kind);
    if (spec.kind == Kind::kFailProbability) {
      why = spec.name + ": the fraction of failed samples is a step function of the gains";
    } else if (spec.kind == Kind::kMaxViolation) {
      why = spec.name + ": the fraction of samples violating the requirement is a step function of the gains";
    } else if (spec.kind == Kind::kMinRobustness) {
      why = spec.name + ": the robustness of a requirement is not differentiated";
    } else if (spec.kind == Kind::kGainMargin || spec.kind == Kind::kPhaseMargin) {
      why = spec.name + ": a margin of the linearised loop, not of the runs";
    } else if (out.at.constraints[c] == spec_.penalty) {
      // a sample it needs failed: the penalty, a constant
    } else if (spec.kind == Kind::kMeanEffort || spec.kind == Kind::kMeanRmse || spec.kind == Kind::kMeanTv) {
      for (long i = 0; i < n && why.empty(); ++i) {
        std::string reason;
        const std::vector<double>* d = MetricDerivative(sens[static_cast<size_t>(i)], metric, reason);
        if (!d) why = spec.name + ": " + sample_name(i) + ": " + reason;
        else
          for (size_t j = 0; j < p; ++j) g[j] += (*d)[j] / static_cast<double>(n) / spec.scale;
      }
    } else {
      // The max over the scenario's samples: the derivative of the one that attains it, when no other ties it.
      const long per = problem_.PerScenario();
      long arg = -1;
      bool tie = false;
      double best = -std::numeric_limits<double>::infinity();
      for (long k = 0; k < per; ++k) {
        const long i = spec.scenario * per + k;
        const double v = ConstraintSampleValue(spec.kind, out.at.samples[static_cast<size_t>(i)].metrics);
        if (v > best) {
          best = v;
          arg = i;
          tie = false;
        } else if (v == best) {
          tie = true;
        }
      }
      if (tie) {
        why = spec.name + ": two samples attain the max (" + FormatDouble(best) + "), so it has no derivative";
      } else {
        std::string reason;
        const std::vector<double>* d = MetricDerivative(sens[static_cast<size_t>(arg)], metric, reason);
        if (!d) why = spec.name + ": " + sample_name(arg) + ": " + reason;
        else
          for (size_t j = 0; j < p; ++j) g[j] = (*d)[j] / spec.scale;
      }
    }
    if (why.empty()) out.constraint_gradients[c] = std::move(g);
  }
  return out;
}

Evaluation Objective::Assemble(const std::vector<double>& x, std::vector<SampleOutcome> samples) const {
  Evaluation e;
  e.x = x;
  e.samples = std::move(samples);
  const long n = problem_.samples();
  e.costs.assign(static_cast<size_t>(n), spec_.penalty);
  for (long i = 0; i < n; ++i) {
    const SampleOutcome& o = e.samples[static_cast<size_t>(i)];
    const size_t s = static_cast<size_t>(problem_.ScenarioOf(i));
    if (!o.ok()) {
      if (e.failed++ == 0)
        e.failure = problem_.scenarios[s].name + (problem_.robust ? " sample " + std::to_string(problem_.DrawOf(i)) : "") +
                    " seed " + std::to_string(problem_.SeedOf(i)) + ": " + StatusName(o.status) +
                    (o.message.empty() ? "" : ": " + o.message);
      continue;
    }
    double j = 0;
    if (spec_.w_rmse > 0) j += spec_.w_rmse * (o.metrics.rmse_rad / normalizers_.rmse[s]);
    if (spec_.w_effort > 0) j += spec_.w_effort * (o.metrics.effort / normalizers_.effort[s]);
    if (spec_.w_tv > 0) j += spec_.w_tv * (o.metrics.tv_u / normalizers_.tv[s]);
    e.costs[static_cast<size_t>(i)] = std::isfinite(j) ? std::min(j, spec_.penalty) : spec_.penalty;
  }
  e.J = Combine(spec_, e.costs);
  std::vector<std::optional<DesignMargins>> margins(problem_.scenarios.size());
  for (const auto& c : spec_.constraints) {
    if (c.kind != ConstraintSpec::Kind::kGainMargin && c.kind != ConstraintSpec::Kind::kPhaseMargin) {
      e.constraints.push_back(ConstraintValue(c, problem_, e.samples, spec_.penalty, spec_.constraint_tol));
      continue;
    }
    // limit - margin, scaled: a deterministic function of the gains, the same on every rank.
    auto& m = margins[static_cast<size_t>(c.scenario)];
    if (!m) m = MarginsOf(problem_, c.scenario, x);
    const std::optional<double>& v = c.kind == ConstraintSpec::Kind::kGainMargin ? m->gain_margin_db : m->phase_margin_deg;
    double value = spec_.penalty;
    if (m->linearised && m->stable) value = v ? (c.limit - *v) / c.scale : -1.0;  // none: no crossover, unbounded
    e.constraints.push_back(value);
  }
  e.feasible = e.failed == 0;
  for (double c : e.constraints) e.feasible = e.feasible && c <= spec_.constraint_tol;
  return e;
}

std::vector<ScenarioSummary> Summarize(const Problem& problem, const Evaluation& e) {
  std::vector<ScenarioSummary> out;
  for (size_t s = 0; s < problem.scenarios.size(); ++s) {
    ScenarioSummary sum{0, 0, 0, 0, 0, 0};
    bool failed = false, overshoot = true;
    for (long k = 0; k < problem.PerScenario(); ++k) {
      const SampleOutcome& o = e.samples[s * static_cast<size_t>(problem.PerScenario()) + static_cast<size_t>(k)];
      if (!o.ok()) {
        failed = true;
        continue;
      }
      sum.rmse_rad += o.metrics.rmse_rad;
      sum.effort += o.metrics.effort;
      sum.tv_u += o.metrics.tv_u;
      sum.max_abs_u = std::max(sum.max_abs_u, o.metrics.max_abs_u);
      sum.saturated_fraction = std::max(sum.saturated_fraction, o.metrics.saturated_fraction);
      if (o.metrics.overshoot_pct)
        sum.overshoot_pct = std::max(sum.overshoot_pct, *o.metrics.overshoot_pct);
      else
        overshoot = false;
    }
    const double k = static_cast<double>(problem.PerScenario());
    sum.rmse_rad /= k;
    sum.effort /= k;
    sum.tv_u /= k;
    if (failed) sum = {kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
    if (!overshoot) sum.overshoot_pct = kNaN;
    out.push_back(sum);
  }
  return out;
}

ScenarioSummary SummarizeSet(const Evaluation& e) {
  ScenarioSummary sum{0, 0, 0, 0, 0, kNaN};
  const double n = static_cast<double>(e.samples.size());
  for (const auto& o : e.samples) {
    if (!o.ok()) return {kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
    sum.rmse_rad += o.metrics.rmse_rad;
    sum.effort += o.metrics.effort;
    sum.tv_u += o.metrics.tv_u;
    sum.max_abs_u = std::max(sum.max_abs_u, o.metrics.max_abs_u);
    sum.saturated_fraction = std::max(sum.saturated_fraction, o.metrics.saturated_fraction);
  }
  sum.rmse_rad /= n;
  sum.effort /= n;
  sum.tv_u /= n;
  return sum;
}

}  // namespace tra::optimize
