#include "montecarlo/accumulate.hpp"

#include "montecarlo/exceedance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "base/format.hpp"
#include "model/options.hpp"
#include "base/number.hpp"
#include "model/plant.hpp"
#include "montecarlo/json_number.hpp"

namespace tra::montecarlo {
namespace {

using ojson = nlohmann::ordered_json;

Interval Wilson(std::uint64_t k, std::uint64_t n) {
  Interval i;
  WilsonInterval(k, n, kZ95, i.lo, i.hi);
  return i;
}

double Fraction(std::uint64_t k, std::uint64_t n) { return n ? static_cast<double>(k) / static_cast<double>(n) : kNaN; }

// The statistics of one metric; the interval of the mean from `boot`'s
// group (bootstrap percentile) if given, else mean -+ t s / sqrt(n).
template <class T = MetricSummary>
T MomentsSummary(const Moments& m, const QuantileSketch& sketch, const PoissonBootstrap* boot = nullptr,
                 size_t group = 0) {
  T s;
  s.n = m.count();
  s.mean = m.mean();
  s.std = m.stddev();
  if (boot) {
    boot->Interval(group, 0.95, s.ci95_mean.lo, s.ci95_mean.hi);
  } else {
    m.MeanInterval(0.95, s.ci95_mean.lo, s.ci95_mean.hi);
  }
  s.p5 = sketch.Quantile(0.05);
  s.p50 = sketch.Quantile(0.50);
  s.p95 = sketch.Quantile(0.95);
  s.p99 = sketch.Quantile(0.99);
  if (m.count()) {
    s.min = Extreme{m.min(), m.argmin()};
    s.max = Extreme{m.max(), m.argmax()};
  }
  return s;
}

// A cell of envelope.csv: CsvNumber, but empty for an infinity too (a value
// that is not finite is as missing here as a NaN).
std::string EnvelopeCell(double v) { return std::isfinite(v) ? CsvNumber(v) : std::string(); }

}  // namespace

bool ReferenceIsUncertain(const Study& study) {
  for (const auto& input : study.inputs)
    if (input.option.rfind("reference.", 0) == 0) return true;
  return false;
}

StudyAccumulator::StudyAccumulator(const Study& study) : study_(study), envelope_times_(EnvelopeTimes(study)) {
  const size_t nc = study.mc.controllers.size();
  controllers_.resize(nc);
  for (auto& c : controllers_) {
    c.violations.assign(study.mc.fail_if.size(), 0);
    c.sketches.assign(kMetricCount, QuantileSketch(kMetricSketchAlpha));
    c.kept_sketches.assign(kMetricCount, QuantileSketch(kMetricSketchAlpha));
    c.input_sketches.assign(study.inputs.size(), QuantileSketch(kMetricSketchAlpha));
    c.envelope.assign(envelope_times_.size(), QuantileSketch(kEnvelopeSketchAlpha));
    const size_t nr = study.requirements.size();
    c.rho_violations.assign(nr, 0);
    c.rho_infinite.assign(nr, 0);
    c.rho_minus_inf.assign(nr, 0);
    c.rho_sketches.assign(nr, QuantileSketch(kMetricSketchAlpha));
    c.minus_rho_sketches.assign(nr, QuantileSketch(kMetricSketchAlpha));
  }
  for (size_t o = 1; o < nc; ++o) {
    PairStats p;
    p.other = o;
    p.diff_sketches.assign(kMetricCount, QuantileSketch(kMetricSketchAlpha));
    pairs_.push_back(std::move(p));
  }
}

void StudyAccumulator::Add(const RunRecord& record) {
  if (record.run != runs_)
    throw std::logic_error("StudyAccumulator::Add: expected run " + std::to_string(runs_) + ", got " +
                           std::to_string(record.run));
  if (record.outcomes.size() != controllers_.size()) throw std::logic_error("StudyAccumulator::Add: wrong outcome count");
  const size_t worst_kept = static_cast<size_t>(study_.mc.worst);
  std::vector<std::uint64_t> bits(controllers_.size());
  for (size_t c = 0; c < controllers_.size(); ++c) {
    ControllerStats& s = controllers_[c];
    const Outcome& out = record.outcomes[c];
    ++s.runs;
    bits[c] = FailureBits(study_, out);
    if (bits[c]) ++s.failed;
    for (size_t r = 0; r < s.rho_violations.size(); ++r) {
      const double rho = out.ok() && r < out.robustness.size() ? out.robustness[r] : kNaN;
      if (!(rho >= 0)) ++s.rho_violations[r];  // rho < 0, or none (a fault)
      if (std::isinf(rho)) {
        ++s.rho_infinite[r];
        if (rho < 0) ++s.rho_minus_inf[r];
      } else if (!std::isnan(rho)) {
        s.rho_sketches[r].Add(rho);
        s.minus_rho_sketches[r].Add(-rho);
      }
    }
    if (!out.ok()) {
      ++s.by_status[StatusName(out.status)];
      if (s.faults.size() < kFaultsListed) s.faults.push_back({record.run, StatusName(out.status), out.message});
      continue;
    }
    ++s.ok;
    const bool lost = LostControl(study_, out);
    s.lost += lost;
    for (size_t r = 0; r < s.violations.size(); ++r)
      if (bits[c] & (std::uint64_t{1} << (r + 1))) ++s.violations[r];
    for (size_t m = 0; m < kMetricCount; ++m) {
      const double v = out.metrics[m];
      if (std::isnan(v)) continue;
      s.moments[m].Add(v, record.run);
      s.sketches[m].Add(v);
      if (lost) continue;
      s.kept_moments[m].Add(v, record.run);
      s.kept_sketches[m].Add(v);
    }
    for (size_t j = 0; j < study_.inputs.size(); ++j)
      s.input_sketches[j].Add(study_.inputs[j].NumericValue(record.inputs[j]));
    const double key = out.metrics[kRmseDeg];
    if (worst_kept > 0 && !std::isnan(key)) {
      auto it = std::find_if(s.worst.begin(), s.worst.end(), [&](const auto& w) { return key > w.first; });
      s.worst.insert(it, {key, record.run});
      if (s.worst.size() > worst_kept) s.worst.pop_back();
    }
  }
  for (PairStats& p : pairs_) {
    const bool fb = bits[0] != 0, fo = bits[p.other] != 0;
    if (fb && fo) {
      ++p.both_failed;
    } else if (fb) {
      ++p.only_baseline_failed;
    } else if (fo) {
      ++p.only_other_failed;
    } else {
      ++p.neither_failed;
    }
    const Outcome& base = record.outcomes[0];
    const Outcome& other = record.outcomes[p.other];
    if (!base.ok() || !other.ok()) continue;
    const bool lb = LostControl(study_, base), lo = LostControl(study_, other);
    p.both_lost += lb && lo;
    p.only_baseline_lost += lb && !lo;
    p.only_other_lost += !lb && lo;
    p.neither_lost += !lb && !lo;
    for (size_t m = 0; m < kMetricCount; ++m) {
      const double a = base.metrics[m], b = other.metrics[m];
      if (std::isnan(a) || std::isnan(b)) continue;
      const double d = b - a;
      p.diff[m].Add(d, record.run);
      p.diff_sketches[m].Add(d);
      if (d < 0) {
        ++p.other_better[m];
      } else if (d == 0) {
        ++p.tied[m];
      }
    }
  }
  ++runs_;
}

void StudyAccumulator::AddEnvelope(const RunRecord& record) {
  for (size_t c = 0; c < controllers_.size() && c < record.outcomes.size(); ++c) {
    const Outcome& out = record.outcomes[c];
    if (!out.ok()) continue;  // a failed run's envelope stops at the failure; keep the band over complete runs
    for (size_t j = 0; j < out.envelope.size() && j < controllers_[c].envelope.size(); ++j)
      if (std::isfinite(out.envelope[j])) controllers_[c].envelope[j].Add(out.envelope[j]);
  }
}

size_t BootstrapGroup(size_t controller, int set, size_t metric) {
  return (2 * controller + static_cast<size_t>(set)) * kMetricCount + metric;
}

SecondPass StudyAccumulator::ReadBack(const std::string& runs_csv) const {
  const size_t nc = controllers_.size(), ni = study_.inputs.size();
  std::vector<std::vector<std::array<Correlation, kMetricCount>>> corr(nc, std::vector<std::array<Correlation, kMetricCount>>(ni));
  std::vector<std::vector<RankIndex>> input_ranks(nc), metric_ranks(nc);
  for (size_t c = 0; c < nc; ++c) {
    for (const auto& s : controllers_[c].input_sketches) input_ranks[c].emplace_back(s);
    for (const auto& s : controllers_[c].sketches) metric_ranks[c].emplace_back(s);
  }
  SecondPass pass;
  pass.bootstrap = std::make_unique<PoissonBootstrap>(study_.mc.seed, study_.mc.bootstrap, 2 * nc * kMetricCount);
  PoissonBootstrap& boot = *pass.bootstrap;
  const bool sobol = study_.mc.sensitivity == Sensitivity::kSobol;
  // Sobol: every metric value by run ([controller][metric][run], NaN where missing).
  std::vector<std::vector<std::vector<double>>> values(
      sobol ? nc : 0, std::vector<std::vector<double>>(kMetricCount, std::vector<double>(runs_, kNaN)));
  // Sobol: every finite rho by run ([controller][requirement][run], NaN for a fault or an infinity).
  const size_t nr = study_.requirements.size();
  std::vector<std::vector<std::vector<double>>> rho_values(
      sobol ? nc : 0, std::vector<std::vector<double>>(nr, std::vector<double>(runs_, kNaN)));
  std::vector<double> x(ni);
  ReadRunsCsv(runs_csv, study_, runs_, [&](const RunRecord& record) {
    boot.Begin(record.run);
    if (sobol)
      for (size_t c = 0; c < nc; ++c) {
        const Outcome& out = record.outcomes[c];
        for (size_t m = 0; m < kMetricCount; ++m) values[c][m][record.run] = out.metrics[m];
        for (size_t r = 0; r < nr && r < out.robustness.size(); ++r)
          if (out.ok() && std::isfinite(out.robustness[r])) rho_values[c][r][record.run] = out.robustness[r];
      }
    for (size_t c = 0; c < nc; ++c) {
      const Outcome& out = record.outcomes[c];
      if (!out.ok()) continue;
      const bool lost = LostControl(study_, out);
      for (size_t j = 0; j < ni; ++j) x[j] = input_ranks[c][j].MidRank(study_.inputs[j].NumericValue(record.inputs[j]));
      for (size_t m = 0; m < kMetricCount; ++m) {
        const double v = out.metrics[m];
        if (std::isnan(v)) continue;
        boot.Add(BootstrapGroup(c, 0, m), v);
        if (!lost) boot.Add(BootstrapGroup(c, 1, m), v);
        const double ry = metric_ranks[c][m].MidRank(v);
        for (size_t j = 0; j < ni; ++j) corr[c][j][m].Add(x[j], ry);
      }
    }
  });
  pass.spearman.assign(nc, std::vector<std::array<double, kMetricCount>>(ni));
  for (size_t c = 0; c < nc; ++c)
    for (size_t j = 0; j < ni; ++j)
      for (size_t m = 0; m < kMetricCount; ++m) pass.spearman[c][j][m] = corr[c][j][m].value();
  if (sobol) {
    pass.sobol.resize(nc);
    for (size_t c = 0; c < nc; ++c)
      for (size_t m = 0; m < kMetricCount; ++m)
        pass.sobol[c][m] = SobolFromRuns(values[c][m], ni, study_.mc.bootstrap, study_.mc.seed);
    pass.sobol_rho.assign(nc, std::vector<SobolIndices>(nr));
    for (size_t c = 0; c < nc; ++c)
      for (size_t r = 0; r < nr; ++r)
        pass.sobol_rho[c][r] = SobolFromRuns(rho_values[c][r], ni, study_.mc.bootstrap, study_.mc.seed);
  }
  return pass;
}

SobolIndices SobolFromRuns(const std::vector<double>& by_run, size_t k, int replicates, std::uint64_t seed) {
  const size_t per_base = k + 2, n = by_run.size() / per_base;
  std::vector<double> f_a(n), f_b(n);
  std::vector<std::vector<double>> f_ab(k, std::vector<double>(n));
  for (size_t b = 0; b < n; ++b) {
    f_a[b] = by_run[b * per_base];
    f_b[b] = by_run[b * per_base + 1];
    for (size_t i = 0; i < k; ++i) f_ab[i][b] = by_run[b * per_base + 2 + i];
  }
  return EstimateSobol(f_a, f_b, f_ab, replicates, seed);
}

namespace {

ojson StudyJson(const Study& study) {
  const McOptions& mc = study.mc;
  ojson s;
  s["study_file"] = mc.origin;
  s["runs"] = mc.runs;
  s["seed"] = mc.seed;
  s["sampling"] = SamplingName(mc.sampling);
  ojson controllers = ojson::array();
  for (ControllerType c : mc.controllers) controllers.push_back(ControllerName(c));
  s["controllers"] = controllers;
  ojson fail_if = ojson::array();
  for (const Requirement& r : mc.fail_if) fail_if.push_back(r.text);
  s["fail_if"] = fail_if;
  s["loss_window"] = mc.loss_window;
  s["loss_band_deg"] = mc.loss_band_deg;
  s["envelope_points"] = mc.envelope_points;
  ojson inputs = ojson::array();
  for (const auto& input : study.inputs) {
    ojson i;
    i["option"] = input.option;
    i["distribution"] = input.distribution.ToString();
    if (!input.distribution.is_choice()) {
      i["mean"] = JsonNumber(input.distribution.Mean());
      i["std"] = JsonNumber(std::sqrt(input.distribution.Variance()));
    }
    i["note"] = input.note;
    inputs.push_back(i);
  }
  s["uncertain"] = inputs;
  s["nominal"] = ResolvedParameters(study.base);
  return s;
}

ojson MethodJson() {
  return {
      {"seeds", "run i: noise seed and inputs from splitmix64 counters of (mc.seed, i) (lhs: and mc.runs); "
                "see src/montecarlo/random.hpp"},
      {"statistics", "over the runs that completed (status ok); a run that did not complete counts as failed"},
      {"ci95_mean", "controllers' metrics: 2.5 and 97.5 % percentiles of the means of mc.bootstrap Poisson-bootstrap "
                    "replicates (weights from mc.seed; stays in the support of a non-negative metric); paired "
                    "differences: mean -+ t(0.975, n-1) s / sqrt(n)"},
      {"lost_control", "completed and departure_deg > mc.loss_band_deg, departure_deg = min |phi(t_k) - phi_d(t_k)| "
                       "over the rows of the last mc.loss_window seconds (a sustained departure); probability over "
                       "the completed runs with a Wilson interval"},
      {"metrics_kept_control", "the metrics over the completed runs that kept control; metrics: over every completed run"},
      {"quantiles", "DDSketch, relative accuracy 0.001 of the order statistic of rank floor(q (n-1))"},
      {"failure_interval", "Wilson score interval, 95 %"},
      {"spearman", "Pearson correlation of mid-ranks, ranks from the sketches (second pass over runs.csv)"},
      {"paired", "d = other - baseline on the samples where both completed; other_better: d < 0"},
  };
}

FailureSummary Failure(const ControllerStats& cs, const McOptions& mc) {
  FailureSummary f;
  f.failed = cs.failed;
  f.probability = Fraction(cs.failed, cs.runs);
  f.wilson95 = Wilson(cs.failed, cs.runs);
  for (size_t r = 0; r < mc.fail_if.size(); ++r)
    f.clauses.push_back({mc.fail_if[r].text, cs.violations[r], Fraction(cs.violations[r], cs.runs),
                         Wilson(cs.violations[r], cs.runs)});
  f.faults = {cs.runs - cs.ok, Fraction(cs.runs - cs.ok, cs.runs), Wilson(cs.runs - cs.ok, cs.runs)};
  return f;
}

// Requirement r of the study for one controller (RequirementSummary).
RequirementSummary RequirementOf(const ControllerStats& cs, const Study& study, size_t r) {
  RequirementSummary o;
  o.name = study.requirements[r].name();
  o.formula = study.requirements[r].text;
  o.runs = cs.runs;
  o.violations = cs.rho_violations[r];
  o.p_violation = Fraction(o.violations, o.runs);
  o.p_violation_ci = Wilson(o.violations, o.runs);
  o.completed = cs.ok;
  o.infinite = cs.rho_infinite[r];
  const QuantileSketch& sketch = cs.rho_sketches[r];
  o.p5 = sketch.Quantile(0.05);
  o.p50 = sketch.Quantile(0.50);
  o.p95 = sketch.Quantile(0.95);
  // P(rho < x) = P(-rho > -x): the exceedance curve of -rho, read backwards;
  // the faults and the runs with rho = -inf are below every threshold. A
  // run with rho = +inf is below none: it is counted in n only.
  const std::uint64_t below_all = (cs.runs - cs.ok) + cs.rho_minus_inf[r];
  const std::uint64_t above_all = cs.rho_infinite[r] - cs.rho_minus_inf[r];
  for (const ExceedancePoint& p : ExceedanceCurve(cs.minus_rho_sketches[r], below_all)) {
    const std::uint64_t n = cs.minus_rho_sketches[r].count() + below_all + above_all;
    double lo = 0, hi = 0;
    WilsonInterval(p.above, n, kZ95, lo, hi);
    o.curve.insert(o.curve.begin(), {-p.x, Fraction(p.above, n), lo, hi});
  }
  return o;
}

LostControlSummary LostControlOf(const ControllerStats& cs, const McOptions& mc) {
  return {"completed, and " + LossOfControlRule(mc), cs.lost,
          cs.ok, Fraction(cs.lost, cs.ok), Wilson(cs.lost, cs.ok)};
}

// Controller c: its runs, faults, loss of control, failures, metrics (over
// every completed run and over those that kept control), worst runs and Spearman's rho.
ControllerSummary ControllerOf(const ControllerStats& cs, const Study& study, const SecondPass& pass, size_t c) {
  const SpearmanTable& spearman = pass.spearman;
  ControllerSummary o;
  o.name = ControllerName(study.mc.controllers[c]);
  o.runs = cs.runs;
  o.ok = cs.ok;
  o.faults.count = cs.runs - cs.ok;
  o.faults.by_status.assign(cs.by_status.begin(), cs.by_status.end());
  for (const auto& f : cs.faults) o.faults.first.push_back({f.run, f.status, f.message});
  o.lost_control = LostControlOf(cs, study.mc);
  o.failure = Failure(cs, study.mc);
  for (size_t m = 0; m < kMetricCount; ++m) {
    o.metrics[m] = MomentsSummary(cs.moments[m], cs.sketches[m], pass.bootstrap.get(), BootstrapGroup(c, 0, m));
    o.metrics_kept_control[m] =
        MomentsSummary(cs.kept_moments[m], cs.kept_sketches[m], pass.bootstrap.get(), BootstrapGroup(c, 1, m));
  }
  for (const auto& [value, run] : cs.worst) o.worst_rmse_deg.push_back({run, value});
  for (size_t m = 0; m < kMetricCount; ++m)
    for (size_t i = 0; i < study.inputs.size(); ++i)
      o.spearman[m].set(study.inputs[i].option, spearman.empty() ? kNaN : spearman[c][i][m]);
  for (size_t r = 0; r < study.requirements.size(); ++r) o.requirements.push_back(RequirementOf(cs, study, r));
  return o;
}

PairSummary PairOf(const PairStats& p, const McOptions& mc) {
  PairSummary o;
  o.baseline = ControllerName(mc.controllers[0]);
  o.other = ControllerName(mc.controllers[p.other]);
  o.difference = o.other + " - " + o.baseline;
  o.failures = {p.both_failed, p.only_baseline_failed, p.only_other_failed, p.neither_failed};
  o.lost_control = {p.both_lost, p.only_baseline_lost, p.only_other_lost, p.neither_lost};
  for (size_t m = 0; m < kMetricCount; ++m) {
    PairedMetric d = MomentsSummary<PairedMetric>(p.diff[m], p.diff_sketches[m]);
    const std::uint64_t n = p.diff[m].count();
    d.fraction_other_better = Fraction(p.other_better[m], n);
    d.wilson95_other_better = Wilson(p.other_better[m], n);
    d.fraction_tied = Fraction(p.tied[m], n);
    o.metrics[m] = d;
  }
  return o;
}

// The input with the largest |rho| with rmse_deg over the controllers.
std::optional<MostInfluential> MostInfluentialOf(const Study& study, const SpearmanTable& spearman) {
  std::optional<MostInfluential> influential;
  double best = -1;
  for (size_t c = 0; c < spearman.size(); ++c) {
    for (size_t i = 0; i < study.inputs.size(); ++i) {
      const double rho = spearman[c][i][kRmseDeg];
      if (std::isfinite(rho) && std::fabs(rho) > best) {
        best = std::fabs(rho);
        influential = MostInfluential{"rmse_deg", study.inputs[i].option, ControllerName(study.mc.controllers[c]), rho};
      }
    }
  }
  return influential;
}

SobolMetricSummary SobolOf(const SobolIndices& ix, const Study& study) {
  SobolMetricSummary o;
  o.n = ix.n;
  o.variance = ix.variance;
  for (size_t i = 0; i < study.inputs.size(); ++i) {
    const std::string& name = study.inputs[i].option;
    o.first.set(name, ix.first[i]);
    o.first_ci95.emplace_back(name, Interval{ix.first_lo[i], ix.first_hi[i]});
    o.first_jansen.set(name, ix.first_jansen[i]);
    o.first_jansen_ci95.emplace_back(name, Interval{ix.first_jansen_lo[i], ix.first_jansen_hi[i]});
    o.total.set(name, ix.total[i]);
    o.total_ci95.emplace_back(name, Interval{ix.total_lo[i], ix.total_hi[i]});
  }
  return o;
}

SobolSummary SobolSummaryOf(const Study& study, const SecondPass& pass) {
  SobolSummary o;
  o.base_samples = SobolBaseSamples(study);
  o.runs_per_controller = study.mc.runs;
  o.design = std::string(kSaltelliDesign) + "; " + kCommonNoise;
  o.first_order = "S_i = mean_n f(B)_n (f(A_B^i)_n - f(A)_n) / V (Saltelli 2010)";
  o.first_order_jansen = "S_i = 1 - mean_n (f(B)_n - f(A_B^i)_n)^2 / (2 V) (Jansen 1999), from the same runs";
  o.ranks = "first_rank and total_rank: the ranks [lo, hi] an input can take when two inputs are ordered only where "
            "their 95 % intervals separate (1: the largest); lo < hi: tied with the inputs whose intervals overlap its own";
  o.total = "ST_i = mean_n (f(A)_n - f(A_B^i)_n)^2 / (2 V) (Jansen 1999)";
  o.ci95 = "percentiles of " + std::to_string(study.mc.bootstrap) +
           " bootstrap resamples of the base rows (fixed seed); a base row with a fault is dropped";
  for (size_t c = 0; c < pass.sobol.size(); ++c) {
    std::array<SobolMetricSummary, kMetricCount> metrics;
    for (size_t m = 0; m < kMetricCount; ++m) metrics[m] = SobolOf(pass.sobol[c][m], study);
    o.controllers.emplace_back(ControllerName(study.mc.controllers[c]), metrics);
    o.rho.emplace_back();
    for (size_t r = 0; c < pass.sobol_rho.size() && r < pass.sobol_rho[c].size(); ++r)
      o.rho.back().emplace_back("rho_" + study.requirements[r].name(), SobolOf(pass.sobol_rho[c][r], study));
  }
  return o;
}

}  // namespace

StudySummary StudyAccumulator::Summary(const SecondPass& pass) const {
  StudySummary s;
  s.title = study_.mc.title;
  s.study_hash = StudyHash(study_);
  s.study = StudyJson(study_);
  s.method = MethodJson();
  s.runs = runs_;
  for (size_t c = 0; c < controllers_.size(); ++c) s.controllers.push_back(ControllerOf(controllers_[c], study_, pass, c));
  for (const PairStats& p : pairs_) s.paired.push_back(PairOf(p, study_.mc));
  s.most_influential = MostInfluentialOf(study_, pass.spearman);
  if (!pass.sobol.empty()) s.sobol = SobolSummaryOf(study_, pass);
  return s;
}

nlohmann::json StudyAccumulator::EnvelopeState() const {
  nlohmann::json state = nlohmann::json::array();
  for (const auto& c : controllers_) {
    nlohmann::json per = nlohmann::json::array();
    for (const auto& sketch : c.envelope) per.push_back(sketch.Export());
    state.push_back(per);
  }
  return state;
}

void StudyAccumulator::MergeEnvelope(const nlohmann::json& state) {
  if (!state.is_array() || state.size() != controllers_.size())
    throw std::invalid_argument("the envelope state does not fit the study");
  for (size_t c = 0; c < controllers_.size(); ++c)
    if (!state[c].is_array() || state[c].size() != controllers_[c].envelope.size())
      throw std::invalid_argument("the envelope state does not fit the study");
  for (size_t c = 0; c < controllers_.size(); ++c) {
    for (size_t j = 0; j < controllers_[c].envelope.size(); ++j) {
      QuantileSketch part(kEnvelopeSketchAlpha);
      part.Import(state[c][j].get<std::vector<long long>>());
      controllers_[c].envelope[j].Merge(part);
    }
  }
}

std::string StudyAccumulator::EnvelopeCsv() const {
  const bool phi_common = !ReferenceIsUncertain(study_);
  std::string s = "t,controller,n,phi_d_deg,e_p5,e_p25,e_p50,e_p75,e_p95,phi_p5,phi_p25,phi_p50,phi_p75,phi_p95\n";
  for (size_t c = 0; c < controllers_.size(); ++c) {
    for (size_t j = 0; j < envelope_times_.size(); ++j) {
      const double t = envelope_times_[j];
      const QuantileSketch& q = controllers_[c].envelope[j];
      const double phi_d = RadToDeg(EvaluateReference(study_.base.reference, t).phi_d);
      s += EnvelopeCell(t) + "," + ControllerName(study_.mc.controllers[c]) + "," + std::to_string(q.count()) + "," +
           (phi_common ? EnvelopeCell(phi_d) : std::string());
      for (double p : {0.05, 0.25, 0.5, 0.75, 0.95}) s += "," + EnvelopeCell(q.Quantile(p));
      for (double p : {0.05, 0.25, 0.5, 0.75, 0.95})
        s += "," + (phi_common ? EnvelopeCell(phi_d + q.Quantile(p)) : std::string());
      s += "\n";
    }
  }
  return s;
}

}  // namespace tra::montecarlo
