#include "optimize/crosscheck.hpp"

#include <algorithm>
#include <cmath>

#include "base/format.hpp"
#include "base/parallel.hpp"
#include "base/text.hpp"
#include "montecarlo/crosscheck.hpp"
#include "optimize/objective.hpp"

namespace tra::optimize {

bool NeedsCrosscheck(const Problem& problem, long n) {
  if (n <= 0) return false;
  for (const auto& sc : problem.scenarios)
    if (sc.params.sim.method != Method::kAdams && sc.params.sim.method != Method::kBdf) return true;
  return false;
}

OptimizeCrosscheck CrosscheckGains(const Problem& problem, const std::vector<double>& x, long n, int threads) {
  OptimizeCrosscheck c;
  std::string methods;
  for (const auto& sc : problem.scenarios) {
    const std::string m = MethodName(sc.params.sim.method);
    if (methods.find(m) == std::string::npos) methods += (methods.empty() ? "" : ",") + m;
  }
  c.method = methods;
  for (const std::uint64_t s : montecarlo::CrosscheckRuns(static_cast<std::uint64_t>(problem.samples()),
                                                         static_cast<std::uint64_t>(std::max(0L, n))))
    c.samples.push_back(static_cast<long>(s));
  Problem cvode = problem;
  for (auto& sc : cvode.scenarios) sc.params.sim.method = Method::kAdams;
  threads = ResolveThreads(threads);
  const SampleFunction fast = SimulationSamples(problem, threads), reference = SimulationSamples(cvode, threads);
  std::vector<std::pair<SampleOutcome, SampleOutcome>> done(c.samples.size());
  ParallelFor(static_cast<long>(c.samples.size()), threads, [&](long i, int w) {
    const long s = c.samples[static_cast<size_t>(i)];
    done[static_cast<size_t>(i)] = {fast(x, s, w), reference(x, s, w)};
  });
  for (const auto& [a, b] : done) {
    if (a.status != b.status) {
      ++c.status_mismatches;
      continue;
    }
    if (!a.ok()) continue;
    const std::pair<const char*, std::pair<double, double>> metrics[] = {
        {"rmse_rad", {a.metrics.rmse_rad, b.metrics.rmse_rad}},
        {"effort", {a.metrics.effort, b.metrics.effort}},
        {"tv_u", {a.metrics.tv_u, b.metrics.tv_u}},
        {"max_abs_u", {a.metrics.max_abs_u, b.metrics.max_abs_u}},
        {"saturated_fraction", {a.metrics.saturated_fraction, b.metrics.saturated_fraction}}};
    double* largest[] = {&c.rmse_rad, &c.effort, &c.tv_u, &c.max_abs_u, &c.saturated_fraction};
    for (size_t m = 0; m < 5; ++m) {
      const auto [u, v] = metrics[m].second;
      const double d = std::fabs(u - v);
      *largest[m] = std::fmax(*largest[m], d);
      const double rel = d / std::fmax(std::fabs(v), 1e-12);
      if (c.largest_metric.empty() || rel > c.largest_relative) {
        c.largest_relative = rel;
        c.largest_metric = metrics[m].first;
      }
    }
  }
  return c;
}

void MergeCrosscheck(OptimizeCrosscheck& into, const OptimizeCrosscheck& c) {
  if (into.samples.empty()) {
    into = c;
    return;
  }
  into.rmse_rad = std::fmax(into.rmse_rad, c.rmse_rad);
  into.effort = std::fmax(into.effort, c.effort);
  into.tv_u = std::fmax(into.tv_u, c.tv_u);
  into.max_abs_u = std::fmax(into.max_abs_u, c.max_abs_u);
  into.saturated_fraction = std::fmax(into.saturated_fraction, c.saturated_fraction);
  if (!c.largest_metric.empty() && (into.largest_metric.empty() || c.largest_relative > into.largest_relative)) {
    into.largest_metric = c.largest_metric;
    into.largest_relative = c.largest_relative;
  }
  into.status_mismatches += c.status_mismatches;
}

nlohmann::ordered_json CrosscheckJson(const OptimizeCrosscheck& c) {
  nlohmann::ordered_json j;
  j["method"] = c.method;
  j["against"] = "adams";
  j["samples"] = c.samples;
  j["max_metric_difference"] = {{"rmse_rad", c.rmse_rad},
                                {"effort", c.effort},
                                {"tv_u", c.tv_u},
                                {"max_abs_u", c.max_abs_u},
                                {"saturated_fraction", c.saturated_fraction}};
  if (!c.largest_metric.empty())
    j["largest_relative_metric_difference"] = {{"metric", c.largest_metric}, {"relative", c.largest_relative}};
  j["status_mismatches"] = c.status_mismatches;
  j["contract"] = {{"rmse_rad", kCrosscheckRmseRad}, {"status", "equal"}};
  j["passed"] = c.passed();
  return j;
}

std::string CrosscheckText(const OptimizeCrosscheck& c, const std::string& what) {
  std::string s = "cross-check of " + what + " (sim.method=" + c.method + ") with CVODE Adams on " +
                  std::to_string(c.samples.size()) + " training samples: RMSE within " + Significant(c.rmse_rad, 3) +
                  " rad";
  if (!c.largest_metric.empty())
    s += ", largest relative metric difference " + c.largest_metric + " " + Significant(c.largest_relative, 3);
  if (c.status_mismatches) s += ", " + std::to_string(c.status_mismatches) + " samples with another status";
  s += c.passed() ? " (contract 1e-6 rad: passed)" : " (contract 1e-6 rad: FAILED)";
  return s;
}

}  // namespace tra::optimize
