#include "bench/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

namespace tra::bench {

std::vector<MethodSpec> MethodsFor(const Scenario& s, bool quick) {
  std::vector<MethodSpec> out;
  const std::vector<double> tols =
      quick ? std::vector<double>{1e-4, 1e-7, 1e-10}
            : std::vector<double>{1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10};
  std::vector<Family> cvode = {Family::kCvodeAdamsExact};
  if (!s.continuous) cvode.push_back(Family::kCvodeAdamsRestart);
  cvode.push_back(Family::kCvodeBdfExact);
  for (Family f : cvode)
    for (double t : tols) out.push_back({f, t});
  // The simulator's explicit integrator, over the same tolerances.
  for (double t : tols) out.push_back({Family::kSimDopri5, t});
  const std::vector<int> rk4 = quick ? std::vector<int>{1, 2} : std::vector<int>{1, 2, 4, 8, 16};
  for (int m : rk4) out.push_back({Family::kRk4, static_cast<double>(m)});
  const std::vector<int> dop = quick ? std::vector<int>{1} : std::vector<int>{1, 2, 4};
  for (int m : dop) out.push_back({Family::kDop853Fixed, static_cast<double>(m)});
  const std::vector<double> dopri = quick ? std::vector<double>{1e-5, 1e-8}
                                          : std::vector<double>{1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11};
  for (double t : dopri) out.push_back({Family::kDopri5, t});
  return out;
}

namespace {

void Progress(const SweepOptions& opt, const char* fmt, const std::string& a, const std::string& b, double x) {
  if (!opt.verbose) return;
  std::fprintf(stderr, fmt, a.c_str(), b.c_str(), x);
  std::fflush(stderr);
}

// Timed runs of one point in one round.
void TimeRound(Runner& runner, Point& pt, double budget, int min_runs, int max_runs) {
  const double start = WallSeconds();
  int runs = 0;
  while (runs < max_runs && (runs < min_runs || WallSeconds() - start < budget)) {
    const double w0 = WallSeconds();
    const double c0 = ThreadCpuSeconds();
    const RunOutput o = runner.Run(pt.method, false);
    const double c1 = ThreadCpuSeconds();
    const double w1 = WallSeconds();
    if (!o.ok) throw std::runtime_error(std::string(FamilyId(pt.method.family)) + " " + pt.method.SettingText() +
                                        " failed: " + o.message);
    pt.wall.push_back(w1 - w0);
    pt.cpu.push_back(c1 - c0);
    ++runs;
  }
}

}  // namespace

std::vector<ScenarioResult> RunSweep(const SweepOptions& opt) {
  std::vector<ScenarioResult> results;
  for (int c : {1, 2})
    for (bool continuous : {false, true}) {
      ScenarioResult r;
      r.scenario = MakeScenario(c, continuous, opt.t_end);
      results.push_back(std::move(r));
    }

  // References, errors and warm-up.
  std::vector<std::unique_ptr<Runner>> runners;
  for (ScenarioResult& r : results) {
    const Scenario& sc = r.scenario;
    runners.push_back(std::make_unique<Runner>(sc));
    Runner& runner = *runners.back();
    const double t0 = WallSeconds();
    r.ref_phi = ReferencePhi(sc, opt.ref_substeps, &r.ref_events);
    r.ref_seconds = WallSeconds() - t0;
    const std::vector<double> check = ReferencePhi(sc, opt.ref_check_substeps, &r.check_ref_events);
    r.agree_dop853 = MaxAbsDifference(r.ref_phi, check);
    const RunOutput bdf = runner.Run({Family::kCvodeBdfExact, opt.ref_cvode_rtol}, true);
    if (!bdf.ok) throw std::runtime_error("CVODE BDF reference failed: " + bdf.message);
    r.agree_cvode = MaxAbsDifference(r.ref_phi, bdf.phi);
    r.cvode_ref_events = bdf.events;
    char what[128];
    std::snprintf(what, sizeof what, "(DOP853 %d vs %d substeps)", opt.ref_substeps, opt.ref_check_substeps);
    Progress(opt, "%s: references agree to %s %.3g rad\n", sc.id, what, r.agree_dop853);
    std::snprintf(what, sizeof what, "(DOP853 %d vs CVODE BDF %g)", opt.ref_substeps, opt.ref_cvode_rtol);
    Progress(opt, "%s: references agree to %s %.3g rad\n", sc.id, what, r.agree_cvode);

    for (const MethodSpec& m : MethodsFor(sc, opt.quick)) {
      Point pt;
      pt.method = m;
      pt.work = runner.Run(m, true);
      if (!pt.work.ok)
        throw std::runtime_error(sc.id + ": " + FamilyId(m.family) + " " + m.SettingText() + " failed: " +
                                 pt.work.message);
      pt.error = MaxAbsDifference(pt.work.phi, r.ref_phi);
      pt.work.phi.clear();
      pt.work.phi.shrink_to_fit();
      runner.Run(m, false);  // second warm-up, metrics only as timed
      r.points.push_back(std::move(pt));
    }
  }

  // Timed rounds, interleaved so that a burst of load elsewhere on the
  // machine falls on many points instead of on one.
  const int rounds = std::max(1, opt.rounds);
  const double budget = opt.min_time / rounds;
  const int min_runs = std::max(1, (opt.min_runs + rounds - 1) / rounds);
  const int max_runs = std::max(min_runs, opt.max_runs / rounds);
  for (int round = 0; round < rounds; ++round) {
    for (size_t i = 0; i < results.size(); ++i) {
      for (Point& pt : results[i].points) TimeRound(*runners[i], pt, budget, min_runs, max_runs);
      if (opt.verbose)
        std::fprintf(stderr, "round %d/%d: %s timed\n", round + 1, rounds, results[i].scenario.id.c_str());
    }
  }
  for (ScenarioResult& r : results)
    for (Point& pt : r.points) {
      pt.wall_s = Summarize(pt.wall);
      pt.cpu_s = Summarize(pt.cpu);
    }
  return results;
}

CostAtAccuracy CostAt(const std::vector<Point>& points, Family family, double target, bool use_cpu) {
  std::vector<const Point*> curve;
  for (const Point& p : points)
    if (p.method.family == family) curve.push_back(&p);
  // Loosest setting first: decreasing tolerance, increasing step count.
  std::sort(curve.begin(), curve.end(), [&](const Point* a, const Point* b) {
    return HasTolerance(family) ? a->method.setting > b->method.setting : a->method.setting < b->method.setting;
  });
  auto time = [&](const Point* p) { return use_cpu ? p->cpu_s.median : p->wall_s.median; };
  auto err = [](const Point* p) { return std::fmax(p->error, 1e-17); };
  CostAtAccuracy best;
  char buf[256];
  for (const Point* p : curve) {
    if (err(p) <= target && time(p) < best.seconds) {
      best.seconds = time(p);
      std::snprintf(buf, sizeof buf, "measured at %s (%.2g rad)", p->method.SettingText().c_str(), p->error);
      best.how = buf;
    }
  }
  for (size_t i = 0; i + 1 < curve.size(); ++i) {
    const Point* a = curve[i];
    const Point* b = curve[i + 1];
    const double ea = err(a), eb = err(b);
    if (!((ea > target && eb <= target) || (eb > target && ea <= target))) continue;
    const double f = (std::log(target) - std::log(ea)) / (std::log(eb) - std::log(ea));
    const double t = std::exp(std::log(time(a)) + f * (std::log(time(b)) - std::log(time(a))));
    if (t < best.seconds) {
      best.seconds = t;
      std::snprintf(buf, sizeof buf, "interpolated between %s (%.2g rad) and %s (%.2g rad)",
                    a->method.SettingText().c_str(), a->error, b->method.SettingText().c_str(), b->error);
      best.how = buf;
    }
  }
  return best;
}

}  // namespace tra::bench
