#include "montecarlo/summary.hpp"

#include <cmath>
#include <stdexcept>

#include "base/errors.hpp"
#include "base/input_file.hpp"
#include "montecarlo/json_number.hpp"
#include "montecarlo/sobol.hpp"

namespace tra::montecarlo {
namespace {

using ojson = nlohmann::ordered_json;

double ReadNumber(const ojson& j, const char* key) { return ReadJsonNumber(j.at(key)); }

ojson IntervalJson(const Interval& i) { return ojson::array({JsonNumber(i.lo), JsonNumber(i.hi)}); }

Interval ReadInterval(const ojson& j) {
  if (!j.is_array() || j.size() != 2)
    throw std::invalid_argument("an interval must be an array of two numbers, is " + j.dump());
  return {ReadJsonNumber(j[0]), ReadJsonNumber(j[1])};
}

ojson NamedJson(const NamedValues& v) {
  ojson o = ojson::object();
  for (const auto& [name, value] : v.items) o[name] = JsonNumber(value);
  return o;
}

NamedValues ReadNamed(const ojson& j) {
  NamedValues v;
  for (const auto& [name, value] : j.items()) v.set(name, ReadJsonNumber(value));
  return v;
}

ojson NamedIntervalsJson(const std::vector<std::pair<std::string, Interval>>& v) {
  ojson o = ojson::object();
  for (const auto& [name, interval] : v) o[name] = IntervalJson(interval);
  return o;
}

std::vector<std::pair<std::string, Interval>> ReadNamedIntervals(const ojson& j) {
  std::vector<std::pair<std::string, Interval>> v;
  for (const auto& [name, value] : j.items()) v.emplace_back(name, ReadInterval(value));
  return v;
}

Interval FindInterval(const std::vector<std::pair<std::string, Interval>>& v, const std::string& name) {
  for (const auto& [n, interval] : v)
    if (n == name) return interval;
  return {};
}

ojson ExtremeJson(const std::optional<Extreme>& e) {
  return e ? ojson{{"value", e->value}, {"run", e->run}} : ojson(nullptr);
}

std::optional<Extreme> ReadExtreme(const ojson& j) {
  if (j.is_null()) return std::nullopt;
  return Extreme{ReadNumber(j, "value"), j.at("run").get<std::uint64_t>()};
}

ojson MetricJson(const MetricSummary& m) {
  ojson j;
  j["n"] = m.n;
  j["mean"] = JsonNumber(m.mean);
  j["std"] = JsonNumber(m.std);
  j["ci95_mean"] = IntervalJson(m.ci95_mean);
  j["p5"] = JsonNumber(m.p5);
  j["p50"] = JsonNumber(m.p50);
  j["p95"] = JsonNumber(m.p95);
  j["p99"] = JsonNumber(m.p99);
  j["min"] = ExtremeJson(m.min);
  j["max"] = ExtremeJson(m.max);
  return j;
}

void ReadMetric(const ojson& j, MetricSummary& m) {
  m.n = j.at("n").get<std::uint64_t>();
  m.mean = ReadNumber(j, "mean");
  m.std = ReadNumber(j, "std");
  m.ci95_mean = ReadInterval(j.at("ci95_mean"));
  m.p5 = ReadNumber(j, "p5");
  m.p50 = ReadNumber(j, "p50");
  m.p95 = ReadNumber(j, "p95");
  m.p99 = ReadNumber(j, "p99");
  m.min = ReadExtreme(j.at("min"));
  m.max = ReadExtreme(j.at("max"));
}

template <class T, class Write>
ojson MetricsJson(const std::array<T, kMetricCount>& metrics, Write write) {
  ojson o;
  for (int m = 0; m < kMetricCount; ++m) o[MetricName(m)] = write(metrics[static_cast<size_t>(m)]);
  return o;
}

template <class T, class Read>
void ReadMetrics(const ojson& j, std::array<T, kMetricCount>& metrics, Read read) {
  for (int m = 0; m < kMetricCount; ++m) read(j.at(MetricName(m)), metrics[static_cast<size_t>(m)]);
}

ojson ProportionJson(const Proportion& p) {
  return {{"count", p.count}, {"probability", JsonNumber(p.probability)}, {"wilson95", IntervalJson(p.wilson95)}};
}

ojson FailureJson(const FailureSummary& f) {
  ojson j;
  j["failed"] = f.failed;
  j["probability"] = JsonNumber(f.probability);
  j["wilson95"] = IntervalJson(f.wilson95);
  ojson clauses = ojson::array();
  for (const ClauseSummary& c : f.clauses)
    clauses.push_back({{"clause", c.clause},
                       {"violations", c.violations},
                       {"probability", JsonNumber(c.probability)},
                       {"wilson95", IntervalJson(c.wilson95)}});
  j["clauses"] = clauses;
  j["faults"] = ProportionJson(f.faults);
  return j;
}

FailureSummary ReadFailure(const ojson& j) {
  FailureSummary f;
  f.failed = j.at("failed").get<std::uint64_t>();
  f.probability = ReadNumber(j, "probability");
  f.wilson95 = ReadInterval(j.at("wilson95"));
  for (const ojson& c : j.at("clauses"))
    f.clauses.push_back({c.at("clause").get<std::string>(), c.at("violations").get<std::uint64_t>(),
                         ReadNumber(c, "probability"), ReadInterval(c.at("wilson95"))});
  const ojson& faults = j.at("faults");
  f.faults = {faults.at("count").get<std::uint64_t>(), ReadNumber(faults, "probability"),
              ReadInterval(faults.at("wilson95"))};
  return f;
}

ojson RequirementJson(const RequirementSummary& r) {
  ojson j;
  j["formula"] = r.formula;
  j["runs"] = r.runs;
  j["violations"] = r.violations;
  j["p_violation"] = JsonNumber(r.p_violation);
  j["p_violation_ci"] = IntervalJson(r.p_violation_ci);
  j["completed"] = r.completed;
  j["infinite"] = r.infinite;
  j["p5"] = JsonNumber(r.p5);
  j["p50"] = JsonNumber(r.p50);
  j["p95"] = JsonNumber(r.p95);
  ojson curve = ojson::array();
  for (const auto& p : r.curve) curve.push_back({JsonNumber(p.x), JsonNumber(p.p), JsonNumber(p.lo), JsonNumber(p.hi)});
  j["violation_curve"] = curve;
  return j;
}

RequirementSummary ReadRequirement(const std::string& name, const ojson& j) {
  RequirementSummary r;
  r.name = name;
  r.formula = j.at("formula").get<std::string>();
  r.runs = j.at("runs").get<std::uint64_t>();
  r.violations = j.at("violations").get<std::uint64_t>();
  r.p_violation = ReadNumber(j, "p_violation");
  r.p_violation_ci = ReadInterval(j.at("p_violation_ci"));
  r.completed = j.at("completed").get<std::uint64_t>();
  r.infinite = j.at("infinite").get<std::uint64_t>();
  r.p5 = ReadNumber(j, "p5");
  r.p50 = ReadNumber(j, "p50");
  r.p95 = ReadNumber(j, "p95");
  for (const ojson& p : j.at("violation_curve")) {
    if (!p.is_array() || p.size() != 4) throw std::invalid_argument("a violation_curve point must be [x, p, lo, hi]");
    r.curve.push_back({ReadJsonNumber(p[0]), ReadJsonNumber(p[1]), ReadJsonNumber(p[2]), ReadJsonNumber(p[3])});
  }
  return r;
}

ojson ControllerJson(const ControllerSummary& c) {
  ojson o;
  o["runs"] = c.runs;
  o["ok"] = c.ok;
  ojson faults;
  faults["count"] = c.faults.count;
  faults["by_status"] = ojson::object();
  for (const auto& [status, count] : c.faults.by_status) faults["by_status"][status] = count;
  ojson listed = ojson::array();
  for (const ListedFault& f : c.faults.first)
    listed.push_back({{"run", f.run}, {"status", f.status}, {"message", f.message}});
  faults["first"] = listed;
  o["faults"] = faults;
  const LostControlSummary& l = c.lost_control;
  o["lost_control"] = {{"criterion", l.criterion},
                       {"count", l.count},
                       {"of_completed", l.of_completed},
                       {"probability", JsonNumber(l.probability)},
                       {"wilson95", IntervalJson(l.wilson95)}};
  o["failure"] = FailureJson(c.failure);
  o["metrics"] = MetricsJson(c.metrics, MetricJson);
  o["metrics_kept_control"] = MetricsJson(c.metrics_kept_control, MetricJson);
  ojson worst = ojson::array();
  for (const WorstRun& w : c.worst_rmse_deg) worst.push_back({{"run", w.run}, {"rmse_deg", w.rmse_deg}});
  o["worst_rmse_deg"] = worst;
  o["spearman"] = MetricsJson(c.spearman, NamedJson);
  if (!c.requirements.empty()) {
    ojson requirements = ojson::object();
    for (const RequirementSummary& r : c.requirements) requirements[r.name] = RequirementJson(r);
    o["requirements"] = requirements;
  }
  return o;
}

ControllerSummary ReadController(const std::string& name, const ojson& o) {
  ControllerSummary c;
  c.name = name;
  c.runs = o.at("runs").get<std::uint64_t>();
  c.ok = o.at("ok").get<std::uint64_t>();
  const ojson& faults = o.at("faults");
  c.faults.count = faults.at("count").get<std::uint64_t>();
  for (const auto& [status, count] : faults.at("by_status").items())
    c.faults.by_status.emplace_back(status, count.get<std::uint64_t>());
  for (const ojson& f : faults.at("first"))
    c.faults.first.push_back(
        {f.at("run").get<std::uint64_t>(), f.at("status").get<std::string>(), f.at("message").get<std::string>()});
  const ojson& l = o.at("lost_control");
  c.lost_control = {l.at("criterion").get<std::string>(), l.at("count").get<std::uint64_t>(),
                    l.at("of_completed").get<std::uint64_t>(), ReadNumber(l, "probability"),
                    ReadInterval(l.at("wilson95"))};
  c.failure = ReadFailure(o.at("failure"));
  ReadMetrics(o.at("metrics"), c.metrics, ReadMetric);
  ReadMetrics(o.at("metrics_kept_control"), c.metrics_kept_control, ReadMetric);
  for (const ojson& w : o.at("worst_rmse_deg"))
    c.worst_rmse_deg.push_back({w.at("run").get<std::uint64_t>(), ReadNumber(w, "rmse_deg")});
  ReadMetrics(o.at("spearman"), c.spearman, [](const ojson& j, NamedValues& v) { v = ReadNamed(j); });
  if (o.contains("requirements"))
    for (const auto& [name, r] : o.at("requirements").items()) c.requirements.push_back(ReadRequirement(name, r));
  return c;
}

ojson CountsJson(const PairCounts& c, const std::string& baseline, const std::string& other) {
  return {{"both", c.both}, {"only_" + baseline, c.only_baseline}, {"only_" + other, c.only_other},
          {"neither", c.neither}};
}

PairCounts ReadCounts(const ojson& j, const std::string& baseline, const std::string& other) {
  return {j.at("both").get<std::uint64_t>(), j.at("only_" + baseline).get<std::uint64_t>(),
          j.at("only_" + other).get<std::uint64_t>(), j.at("neither").get<std::uint64_t>()};
}

ojson PairJson(const PairSummary& p) {
  ojson o;
  o["baseline"] = p.baseline;
  o["other"] = p.other;
  o["difference"] = p.difference;
  o["failures"] = CountsJson(p.failures, p.baseline, p.other);
  o["lost_control"] = CountsJson(p.lost_control, p.baseline, p.other);
  o["metrics"] = MetricsJson(p.metrics, [&](const PairedMetric& d) {
    ojson j = MetricJson(d);
    j["fraction_" + p.other + "_better"] = JsonNumber(d.fraction_other_better);
    j["wilson95_" + p.other + "_better"] = IntervalJson(d.wilson95_other_better);
    j["fraction_tied"] = JsonNumber(d.fraction_tied);
    return j;
  });
  return o;
}

PairSummary ReadPair(const ojson& o) {
  PairSummary p;
  p.baseline = o.at("baseline").get<std::string>();
  p.other = o.at("other").get<std::string>();
  p.difference = o.at("difference").get<std::string>();
  p.failures = ReadCounts(o.at("failures"), p.baseline, p.other);
  p.lost_control = ReadCounts(o.at("lost_control"), p.baseline, p.other);
  ReadMetrics(o.at("metrics"), p.metrics, [&](const ojson& j, PairedMetric& d) {
    ReadMetric(j, d);
    d.fraction_other_better = ReadNumber(j, ("fraction_" + p.other + "_better").c_str());
    d.wilson95_other_better = ReadInterval(j.at("wilson95_" + p.other + "_better"));
    d.fraction_tied = ReadNumber(j, "fraction_tied");
  });
  return p;
}

// The rank range of each input from its interval (RankRanges): [lo, hi], null when not finite.
ojson RanksJson(const std::vector<std::pair<std::string, Interval>>& ci95) {
  std::vector<double> lo, hi;
  for (const auto& [name, ci] : ci95) {
    lo.push_back(ci.lo);
    hi.push_back(ci.hi);
  }
  const std::vector<RankRange> ranks = RankRanges(lo, hi);
  ojson o = ojson::object();
  for (size_t i = 0; i < ci95.size(); ++i)
    o[ci95[i].first] = ranks[i].lo > 0 ? ojson::array({ranks[i].lo, ranks[i].hi}) : ojson(nullptr);
  return o;
}

ojson SobolMetricJson(const SobolMetricSummary& s) {
  ojson o;
  o["n"] = s.n;
  o["variance"] = JsonNumber(s.variance);
  o["first"] = NamedJson(s.first);
  o["first_ci95"] = NamedIntervalsJson(s.first_ci95);
  o["first_rank"] = RanksJson(s.first_ci95);
  o["first_jansen"] = NamedJson(s.first_jansen);
  o["first_jansen_ci95"] = NamedIntervalsJson(s.first_jansen_ci95);
  o["total"] = NamedJson(s.total);
  o["total_ci95"] = NamedIntervalsJson(s.total_ci95);
  o["total_rank"] = RanksJson(s.total_ci95);
  return o;
}

void ReadSobolMetric(const ojson& o, SobolMetricSummary& s) {
  s.n = o.at("n").get<std::uint64_t>();
  s.variance = ReadNumber(o, "variance");
  s.first = ReadNamed(o.at("first"));
  s.first_ci95 = ReadNamedIntervals(o.at("first_ci95"));
  s.total = ReadNamed(o.at("total"));
  s.total_ci95 = ReadNamedIntervals(o.at("total_ci95"));
  if (o.contains("first_jansen")) {
    s.first_jansen = ReadNamed(o.at("first_jansen"));
    s.first_jansen_ci95 = ReadNamedIntervals(o.at("first_jansen_ci95"));
  }
}

ojson SobolJson(const SobolSummary& s) {
  ojson o;
  o["base_samples"] = s.base_samples;
  o["runs_per_controller"] = s.runs_per_controller;
  o["design"] = s.design;
  o["first_order"] = s.first_order;
  o["first_order_jansen"] = s.first_order_jansen;
  o["total"] = s.total;
  o["ci95"] = s.ci95;
  o["ranks"] = s.ranks;
  ojson per;
  for (size_t c = 0; c < s.controllers.size(); ++c) {
    const auto& [name, metrics] = s.controllers[c];
    per[name] = MetricsJson(metrics, SobolMetricJson);
    if (c < s.rho.size())
      for (const auto& [column, indices] : s.rho[c]) per[name][column] = SobolMetricJson(indices);
  }
  o["controllers"] = per;
  return o;
}

SobolSummary ReadSobol(const ojson& o) {
  SobolSummary s;
  s.base_samples = o.at("base_samples").get<std::uint64_t>();
  s.runs_per_controller = o.at("runs_per_controller").get<std::uint64_t>();
  s.design = o.at("design").get<std::string>();
  s.first_order = o.at("first_order").get<std::string>();
  if (o.contains("first_order_jansen")) s.first_order_jansen = o["first_order_jansen"].get<std::string>();
  s.total = o.at("total").get<std::string>();
  s.ci95 = o.at("ci95").get<std::string>();
  if (o.contains("ranks")) s.ranks = o["ranks"].get<std::string>();
  for (const auto& [name, metrics] : o.at("controllers").items()) {
    s.controllers.emplace_back(name, std::array<SobolMetricSummary, kMetricCount>());
    ReadMetrics(metrics, s.controllers.back().second, ReadSobolMetric);
    s.rho.emplace_back();
    for (const auto& [column, indices] : metrics.items()) {
      if (column.rfind("rho_", 0) != 0) continue;
      s.rho.back().emplace_back(column, SobolMetricSummary());
      ReadSobolMetric(indices, s.rho.back().back().second);
    }
  }
  return s;
}

}  // namespace

ojson PerformanceJson(const PerformanceSummary& p) {
  ojson perf;
  perf["note"] = p.note;
  perf["wall_s"] = p.wall_s;
  perf["sessions"] = p.sessions;
  perf["session_wall_s"] = p.session_wall_s;
  perf["session_simulation_s"] = p.session_simulation_s;
  perf["session_simulation_cpu_s_rank0"] = p.session_simulation_cpu_s_rank0;
  perf["session_runs"] = p.session_runs;
  perf["runs_per_s"] = p.runs_per_s;
  perf["simulations_per_s"] = p.simulations_per_s;
  perf["threads_per_rank"] = p.threads_per_rank;
  perf["ranks"] = p.ranks;
  perf["lanes"] = p.lanes;
  if (p.shards) perf["shards"] = p.shards;
  return perf;
}

PerformanceSummary ReadPerformance(const ojson& o) {
  PerformanceSummary p;
  p.note = o.at("note").get<std::string>();
  p.wall_s = ReadNumber(o, "wall_s");
  p.sessions = o.at("sessions").get<int>();
  p.session_wall_s = ReadNumber(o, "session_wall_s");
  p.session_simulation_s = ReadNumber(o, "session_simulation_s");
  p.session_simulation_cpu_s_rank0 = ReadNumber(o, "session_simulation_cpu_s_rank0");
  p.session_runs = o.at("session_runs").get<std::uint64_t>();
  p.runs_per_s = ReadNumber(o, "runs_per_s");
  p.simulations_per_s = ReadNumber(o, "simulations_per_s");
  p.threads_per_rank = o.at("threads_per_rank").get<std::uint64_t>();
  p.ranks = o.at("ranks").get<int>();
  p.lanes = o.value("lanes", 1);
  p.shards = o.value("shards", std::uint64_t{0});
  return p;
}


double NamedValues::at(const std::string& name) const {
  for (const auto& [n, v] : items)
    if (n == name) return v;
  return kNaN;
}

Interval SobolMetricSummary::first_interval(const std::string& input) const { return FindInterval(first_ci95, input); }
Interval SobolMetricSummary::total_interval(const std::string& input) const { return FindInterval(total_ci95, input); }
Interval SobolMetricSummary::first_jansen_interval(const std::string& input) const {
  return FindInterval(first_jansen_ci95, input);
}

const SobolMetricSummary& SobolSummary::of(const std::string& name, int metric) const {
  for (const auto& [n, metrics] : controllers)
    if (n == name) return metrics[static_cast<size_t>(metric)];
  throw std::out_of_range("the Sobol summary has no controller " + name);
}

const SobolMetricSummary* SobolSummary::rho_of(const std::string& name, const std::string& column) const {
  for (size_t c = 0; c < controllers.size() && c < rho.size(); ++c) {
    if (controllers[c].first != name) continue;
    for (const auto& [n, indices] : rho[c])
      if (n == column) return &indices;
  }
  return nullptr;
}

const ControllerSummary& StudySummary::of(const std::string& name) const {
  for (const ControllerSummary& c : controllers)
    if (c.name == name) return c;
  throw std::out_of_range("the summary has no controller " + name);
}

void to_json(ojson& j, const StudySummary& s) {
  j = ojson();
  j["title"] = s.title;
  j["study_hash"] = s.study_hash;
  j["study"] = s.study;
  j["method"] = s.method;
  j["runs"] = s.runs;
  ojson per = ojson::object();
  for (const ControllerSummary& c : s.controllers) per[c.name] = ControllerJson(c);
  j["controllers"] = per;
  ojson pairs = ojson::array();
  for (const PairSummary& p : s.paired) pairs.push_back(PairJson(p));
  j["paired"] = pairs;
  j["most_influential"] = s.most_influential ? ojson{{"metric", s.most_influential->metric},
                                                     {"input", s.most_influential->input},
                                                     {"controller", s.most_influential->controller},
                                                     {"rho", s.most_influential->rho}}
                                             : ojson(nullptr);
  if (s.sobol) j["sobol"] = SobolJson(*s.sobol);
  if (s.performance) j["performance"] = PerformanceJson(*s.performance);
  if (s.crosscheck) j["crosscheck"] = CrosscheckJson(*s.crosscheck);
}

void from_json(const ojson& j, StudySummary& s) {
  s = StudySummary();
  s.title = j.at("title").get<std::string>();
  if (j.contains("study_hash")) s.study_hash = j["study_hash"].get<std::string>();
  s.study = j.at("study");
  s.method = j.at("method");
  s.runs = j.at("runs").get<std::uint64_t>();
  for (const auto& [name, c] : j.at("controllers").items()) s.controllers.push_back(ReadController(name, c));
  for (const ojson& p : j.at("paired")) s.paired.push_back(ReadPair(p));
  const ojson& mi = j.at("most_influential");
  if (!mi.is_null())
    s.most_influential = MostInfluential{mi.at("metric").get<std::string>(), mi.at("input").get<std::string>(),
                                         mi.at("controller").get<std::string>(), ReadNumber(mi, "rho")};
  if (j.contains("sobol")) s.sobol = ReadSobol(j["sobol"]);
  if (j.contains("performance")) s.performance = ReadPerformance(j["performance"]);
  if (j.contains("crosscheck")) s.crosscheck = CrosscheckFromJson(j["crosscheck"]);
}

std::string SummaryText(const StudySummary& summary) { return ojson(summary).dump(2) + "\n"; }

StudySummary ReadSummary(const std::string& path) {
  const std::string text = ReadInputFile(path, "summary.json of tra montecarlo");
  try {
    return ojson::parse(text).get<StudySummary>();
  } catch (const ojson::exception& e) {
    throw UsageError(path + ": not a summary.json of tra montecarlo (" + e.what() + ")");
  } catch (const std::invalid_argument& e) {
    throw UsageError(path + ": not a summary.json of tra montecarlo (" + e.what() + ")");
  }
}

}  // namespace tra::montecarlo
