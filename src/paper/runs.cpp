#include "paper/runs.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <atomic>
#include <iostream>

#include "base/parallel.hpp"
#include "base/progress.hpp"
#include "io/noise_file.hpp"
#include "model/options.hpp"
#include "io/study.hpp"
#include "model/options.hpp"
#include "model/plant.hpp"
#include "sim/simulator.hpp"

namespace tra::paper {

void ExtraAccumulator::Add(const TrajectoryRow& row) {
  ++rows_;
  max_abs_f_r_ = std::fmax(max_abs_f_r_, std::fabs(row.f_r));
  if (row.t < kWindowStart) return;
  const double e = row.phi - row.phi_ref;
  sum_sq_ += e * e;
  ++window_rows_;
  if (std::fabs(e) > max_abs_) {
    max_abs_ = std::fabs(e);
    t_max_ = row.t;
  }
}

ExtraMetrics ExtraAccumulator::Finish() const {
  ExtraMetrics w;
  if (rows_ > 0) w.max_abs_f_r = max_abs_f_r_;
  if (window_rows_ == 0) return w;
  w.rmse_deg = RadToDeg(std::sqrt(sum_sq_ / static_cast<double>(window_rows_)));
  w.max_abs_e_deg = RadToDeg(max_abs_);
  w.t_max_abs_e = t_max_;
  return w;
}

Cases LoadCases(const std::string& studies_dir) {
  Cases cases;
  cases.case1 = LoadStudyFile(studies_dir + "/case1.ini");
  cases.case2 = LoadStudyFile(studies_dir + "/case2.ini");
  return cases;
}

std::string CaseName(int case_index) { return "case" + std::to_string(case_index + 1); }

std::string FormatOverrides(const Overrides& overrides) {
  std::string out;
  for (const auto& [key, value] : overrides) out += (out.empty() ? "" : ";") + key + "=" + value;
  return out;
}

Params RunParams(const Cases& cases, int case_index, int controller_index, const Overrides& overrides) {
  Params p = cases[case_index];
  SetOption(p, "controller.type", ControllerName(ControllerOf(controller_index)));
  for (const auto& [key, value] : overrides) SetOption(p, key, value);
  p.Validate();
  return p;
}

void ExecuteRuns(std::vector<Run>& runs, const std::vector<bool>& keep_rows, int jobs) {
  const int threads = std::max(1, std::min<int>(jobs, static_cast<int>(runs.size())));
  std::vector<Simulator> simulators(static_cast<size_t>(threads));
  Progress progress(std::cerr, Progress::Auto(std::cerr), "tra reproduce", runs.size(), "runs");
  std::atomic<std::uint64_t> done{0};
  ParallelFor(static_cast<long>(runs.size()), threads, [&](long i, int worker) {
    Run& run = runs[static_cast<size_t>(i)];
    ExtraAccumulator extra;
    const bool keep = static_cast<size_t>(i) < keep_rows.size() && keep_rows[static_cast<size_t>(i)];
    if (keep) run.rows.reserve(static_cast<size_t>(run.params.GridIntervals()) + 1);
    const auto noise = ReadRunNoise(run.params);
    run.result = simulators[static_cast<size_t>(worker)].Run(
        run.params,
        [&](const TrajectoryRow& row) {
          extra.Add(row);
          if (keep) run.rows.push_back(row);
        },
        noise ? &*noise : nullptr);
    run.extra = extra.Finish();
    progress.Update(done.fetch_add(1) + 1);
  });
  for (const Run& run : runs) {
    if (!run.result.ok()) {
      throw RunFailure(CaseName(run.case_index) + " " + std::string(ControllerName(ControllerOf(run.controller_index))) +
                       (run.overrides.empty() ? std::string() : " with " + FormatOverrides(run.overrides)) + ": " +
                       StatusName(run.result.status) + ": " + run.result.message);
    }
  }
}

double ReferenceAtZeroDeg(const Params& params) {
  return RadToDeg(EvaluateReference(params.reference, 0.0).phi_d);
}

std::vector<Reading> Readings(const Cases& cases) {
  std::vector<Reading> r;
  auto both = [](std::string id, std::string label, Overrides overrides, bool extra = false) {
    Reading reading;
    reading.id = std::move(id);
    reading.label = std::move(label);
    reading.overrides[0] = overrides;
    reading.overrides[1] = overrides;
    reading.extra = extra;
    return reading;
  };
  r.push_back(both("baseline", "baseline (docs/model.md defaults, the studies as committed)", {}));
  // The literal eq. 27 with the baseline's mu_k, so that the row changes the
  // law and nothing else (see the report for why no mu_k keeps the mass still).
  r.push_back(both("friction_paper", "`mass.friction=paper` (literal eq. 27), mu_k = 0.08 (difference 6)",
                   {{"mass.friction", "paper"}, {"mass.mu_k", "0.08"}}));
  r.push_back(both("adaptation_algebraic", "`controller.adaptation=algebraic` (f_hat = s)",
                   {{"controller.adaptation", "algebraic"}}));
  // J_m of each case's study, halved and doubled.
  for (const auto& [id, factor, word] : {std::tuple<const char*, double, const char*>{"J_m_half", 0.5, "halved"},
                                         {"J_m_double", 2.0, "doubled"}}) {
    Reading reading;
    reading.id = id;
    for (int i = 0; i < kCaseCount; ++i) reading.overrides[i] = {{"mass.J_m", FormatDouble(cases[i].mass.J_m * factor)}};
    reading.label = std::string("J_m ") + word + ": `mass.J_m=" + reading.overrides[0][0].second + "`";
    if (reading.overrides[1][0].second != reading.overrides[0][0].second)
      reading.label += " (Case 2: " + reading.overrides[1][0].second + ")";
    r.push_back(reading);
  }
  for (const char* mu : {"0.04", "0.12"}) {
    r.push_back(both(std::string("mu_") + mu, std::string("mu_k = mu_s = ") + mu,
                     {{"mass.mu_k", mu}, {"mass.mu_s", mu}}));
  }
  for (const char* omega : {"0.5", "2"}) {
    Reading reading = both(std::string("omega_") + omega,
                           std::string("cosine `reference.omega=") + omega + "` rad/s",
                           {{"reference.omega", omega}});
    for (int i = 0; i < kCaseCount; ++i)
      reading.applies[i] = cases[i].reference.type == ReferenceType::kCosine;
    r.push_back(reading);
  }
  for (const char* noise : {"0", "0.5"}) {
    r.push_back(both(std::string("noise_") + noise, std::string("`sensor.noise_std_deg=") + noise + "`",
                     {{"sensor.noise_std_deg", noise}}));
  }
  r.push_back(both("adaptation_none", "`controller.adaptation=none` (f_hat = 0)", {{"controller.adaptation", "none"}},
                   true));
  r.push_back(both("phi0_plus10", "`sim.phi0_deg=10` (eq. 26's sign)", {{"sim.phi0_deg", "10"}}, true));
  {
    Reading reading = both("phi0_on_reference", "`sim.phi0_deg` = phi_d(0): no initial error", {}, true);
    for (int i = 0; i < kCaseCount; ++i)
      reading.overrides[i] = {{"sim.phi0_deg", FormatDouble(ReferenceAtZeroDeg(cases[i]))}};
    r.push_back(reading);
  }
  return r;
}

}  // namespace tra::paper
