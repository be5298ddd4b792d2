#include "montecarlo/crosscheck.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <memory>

#include "base/format.hpp"
#include "base/text.hpp"
#include "base/parallel.hpp"
#include "montecarlo/run.hpp"
#include "sim/simulator.hpp"
#include "montecarlo/json_number.hpp"

namespace tra::montecarlo {

namespace {

// One sample with every controller: its records and the grid values of phi
// and l_m, per controller.
struct Sampled {
  RunRecord record;
  std::vector<std::vector<double>> phi, l_m;
};

Sampled SimulateKept(const Study& study, const Sampler& sampler, std::uint64_t run, Simulator& simulator) {
  Sampled s;
  s.phi.resize(study.mc.controllers.size());
  s.l_m.resize(study.mc.controllers.size());
  const RowTap tap = [&s](size_t c, const TrajectoryRow& row) {
    s.phi[c].push_back(row.phi);
    s.l_m[c].push_back(row.l_m);
  };
  s.record = SimulateSample(study, sampler, run, simulator, {}, &tap);
  return s;
}

double MaxDifference(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return INFINITY;
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::fmax(m, std::fabs(a[i] - b[i]));
  return m;
}

// Folds the comparison of one sample into the result.
void Compare(const Study& study, const Sampled& a, const Sampled& b, CrosscheckResult& r) {
  for (size_t c = 0; c < study.mc.controllers.size(); ++c) {
    const Outcome& oa = a.record.outcomes[c];
    const Outcome& ob = b.record.outcomes[c];
    if (oa.status != ob.status) {
      ++r.mismatched_status;
      continue;
    }
    if (!oa.ok()) continue;
    const double dphi = MaxDifference(a.phi[c], b.phi[c]);
    if (!(dphi <= r.phi_rad)) {
      r.phi_rad = dphi;
      r.phi_run = a.record.run;
      r.phi_controller = ControllerName(study.mc.controllers[c]);
    }
    r.l_m_m = std::fmax(r.l_m_m, MaxDifference(a.l_m[c], b.l_m[c]));
    for (int m = 0; m < kMetricCount; ++m) {
      const double x = oa.metrics[static_cast<size_t>(m)], y = ob.metrics[static_cast<size_t>(m)];
      if (std::isnan(x) && std::isnan(y)) continue;
      const double d = std::fabs(x - y);
      r.metric_difference[static_cast<size_t>(m)] = std::fmax(r.metric_difference[static_cast<size_t>(m)], d);
      const double rel = d / std::fmax(std::fabs(y), 1e-12);
      if (r.largest_metric < 0 || rel > r.largest_relative) {
        r.largest_metric = m;
        r.largest_relative = rel;
      }
    }
  }
}

}  // namespace

std::vector<std::uint64_t> CrosscheckRuns(std::uint64_t runs, std::uint64_t n) {
  std::vector<std::uint64_t> out;
  const std::uint64_t k = std::min(runs, n);
  for (std::uint64_t j = 0; j < k; ++j) out.push_back(j * runs / k);
  return out;
}

std::optional<CrosscheckResult> StudyCrosscheck(const Study& study, int threads) {
  const Method method = study.base.sim.method;
  if (study.mc.crosscheck == 0 || method == Method::kAdams || method == Method::kBdf) return std::nullopt;
  return Crosscheck(study, threads);
}

CrosscheckResult Crosscheck(const Study& study, int threads) {
  CrosscheckResult r;
  r.method = MethodName(study.base.sim.method);
  r.runs = CrosscheckRuns(study.mc.runs, study.mc.crosscheck);
  r.metric_difference.assign(kMetricCount, 0.0);
  Study cvode = study;
  cvode.base.sim.method = Method::kAdams;
  const Sampler sampler(study.mc.sampling, study.mc.seed, study.mc.runs, study.inputs.size());
  std::vector<std::pair<Sampled, Sampled>> done(r.runs.size());
  std::vector<std::unique_ptr<Simulator>> sims;
  for (int w = 0; w < std::max(1, threads); ++w) sims.push_back(std::make_unique<Simulator>());
  ParallelFor(static_cast<long>(r.runs.size()), threads, [&](long i, int w) {
    Simulator& sim = *sims[static_cast<size_t>(w)];
    const std::uint64_t run = r.runs[static_cast<size_t>(i)];
    done[static_cast<size_t>(i)] = {SimulateKept(study, sampler, run, sim), SimulateKept(cvode, sampler, run, sim)};
  });
  for (const auto& [a, b] : done) Compare(study, a, b, r);
  return r;
}

nlohmann::ordered_json CrosscheckJson(const CrosscheckResult& r) {
  nlohmann::ordered_json j;
  j["method"] = r.method;
  j["against"] = "adams";
  j["runs"] = r.runs;
  j["max_phi_difference_rad"] = r.phi_rad;
  j["max_phi_difference_at"] = {{"run", r.phi_run}, {"controller", r.phi_controller}};
  j["max_l_m_difference_m"] = r.l_m_m;
  nlohmann::ordered_json metrics = nlohmann::ordered_json::object();
  for (int m = 0; m < kMetricCount; ++m) metrics[MetricName(m)] = r.metric_difference[static_cast<size_t>(m)];
  j["max_metric_difference"] = metrics;
  if (r.largest_metric >= 0)
    j["largest_relative_metric_difference"] = {{"metric", MetricName(r.largest_metric)},
                                               {"relative", r.largest_relative}};
  j["status_mismatches"] = r.mismatched_status;
  j["contract"] = {{"phi_rad", kCrosscheckPhiRad}, {"l_m_m", kCrosscheckLmM}};
  j["passed"] = r.passed();
  return j;
}


CrosscheckResult CrosscheckFromJson(const nlohmann::ordered_json& j) {
  CrosscheckResult r;
  r.method = j.at("method").get<std::string>();
  r.runs = j.at("runs").get<std::vector<std::uint64_t>>();
  r.phi_rad = ReadJsonNumber(j.at("max_phi_difference_rad"));
  r.phi_run = j.at("max_phi_difference_at").at("run").get<std::uint64_t>();
  r.phi_controller = j.at("max_phi_difference_at").at("controller").get<std::string>();
  r.l_m_m = ReadJsonNumber(j.at("max_l_m_difference_m"));
  r.metric_difference.assign(kMetricCount, std::numeric_limits<double>::quiet_NaN());
  for (int m = 0; m < kMetricCount; ++m)
    r.metric_difference[static_cast<size_t>(m)] = ReadJsonNumber(j.at("max_metric_difference").at(MetricName(m)));
  if (j.contains("largest_relative_metric_difference")) {
    const nlohmann::ordered_json& l = j["largest_relative_metric_difference"];
    r.largest_metric = FindMetric(l.at("metric").get<std::string>());
    r.largest_relative = ReadJsonNumber(l.at("relative"));
  }
  r.mismatched_status = j.at("status_mismatches").get<int>();
  if (j.at("passed").get<bool>() != r.passed())
    throw std::invalid_argument("crosscheck: 'passed' does not agree with the differences");
  return r;
}


std::string CrosscheckText(const CrosscheckResult& r) {
  std::string s = "cross-check of sim.method=" + r.method + " with CVODE Adams on " + std::to_string(r.runs.size()) +
                  " samples: phi within " + Significant(r.phi_rad, 3) + " rad, l_m within " +
                  Significant(r.l_m_m, 3) + " m";
  if (r.largest_metric >= 0)
    s += ", largest metric difference " + std::string(MetricName(r.largest_metric)) + " " +
         Significant(r.metric_difference[static_cast<size_t>(r.largest_metric)], 3) + " (relative " +
         Significant(r.largest_relative, 3) + ")";
  if (r.mismatched_status) s += ", " + std::to_string(r.mismatched_status) + " runs with another status";
  s += r.passed() ? " (contract 1e-6: passed)" : " (contract 1e-6: FAILED)";
  return s;
}

}  // namespace tra::montecarlo
