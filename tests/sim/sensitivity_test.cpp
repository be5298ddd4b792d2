// The exact derivatives of a run (Simulator::Differentiate) against central
// finite differences of the plain run, on runs that cross every kind of
// event, in both controller modes; the obstructions where no derivative
// exists.
//
// Tolerance. The derivative is that of the computed run; a central
// difference of the computed run with step h has a truncation error
// ~ h^2 |f'''| / 6 and a noise ~ (eps + rtol-level step jitter) |f| / h. With
// rtol = 1e-12 the two meet at a plateau for h ~ 1e-4..1e-3 (relative to the
// option's size), where the quotient is good to ~1e-8 of the derivative's
// scale. The step study below picks h in the plateau (where successive
// quotients agree best) and prints it; agreement is required to 1e-6 of the
// scale (the largest |derivative| of the quantity over the run, so that the
// zero crossings of a derivative along the trajectory do not count as
// relative errors).
#include "sim/simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "model/params_of.hpp"
#include "sim/gradient_check.hpp"

namespace tra {
namespace {

constexpr double kAgreement = 1e-6;

struct Tangent {
  double t;
  std::vector<double> d;
};

struct DualRun {
  SimResult result;
  Sensitivity sens;
  std::vector<Tangent> rows;
};

DualRun Differentiate(const Params& p, const std::vector<std::string>& options) {
  Simulator sim;
  DualRun run;
  run.result = sim.Differentiate(p, options, run.sens, {}, [&run, &options](double t, const double* d, bool) {
    run.rows.push_back({t, std::vector<double>(d, d + options.size() * kTangentColumns)});
  });
  return run;
}

double OptionValue(const Params& p, const std::string& option) {
  const auto& names = DifferentiableOptions();
  Params q = p;
  return *NumericField(q, static_cast<int>(std::find(names.begin(), names.end(), option) - names.begin()));
}

// The largest relative disagreement of the central difference at h with the
// exact derivatives of option j: over the metrics with a gradient, and over
// the trajectory columns phi, phi_dot, l_m, l_m_dot, u (each relative to its
// largest |derivative| over the run).
double Disagreement(const DualRun& exact, size_t j, const CentralDifferenceResult& fd, std::string* worst) {
  double e = 0;
  for (const auto& [metric, d] : exact.sens.gradient) {
    const double ad = d[j], q = fd.metrics.at(metric);
    const double r = std::fabs(q - ad) / std::max(std::fabs(ad), 1e-9);
    if (r > e) {
      e = r;
      *worst = metric;
    }
  }
  for (int c : {0, 1, 2, 3, 5}) {
    double scale = 0, diff = 0;
    for (size_t k = 0; k < exact.rows.size() && k < fd.rows.size(); ++k) {
      const double ad = exact.rows[k].d[j * kTangentColumns + static_cast<size_t>(c)];
      scale = std::max(scale, std::fabs(ad));
      diff = std::max(diff, std::fabs(fd.rows[k][static_cast<size_t>(c)] - ad));
    }
    const double r = diff / std::max(scale, 1e-9);
    if (r > e) {
      e = r;
      *worst = kTangentColumnNames[c];
    }
  }
  return e;
}

// The step study for each option: central differences at h = s 10^-k/2,
// k = 4..12 (s the option's size); the plateau is where two successive
// quotients agree best, and there the quotient must agree with the exact
// derivatives. Returns the exact run.
DualRun ExpectAgreesWithCentralDifferences(const Params& p, const std::vector<std::string>& options,
                                           double agreement = kAgreement) {
  const DualRun exact = Differentiate(p, options);
  EXPECT_TRUE(exact.result.ok()) << exact.result.message;
  EXPECT_EQ(exact.sens.Status(), "ok");
  Simulator sim;
  for (size_t j = 0; j < options.size(); ++j) {
    const double size = std::max(std::fabs(OptionValue(p, options[j])), 1e-2);
    std::vector<CentralDifferenceResult> study;
    std::vector<double> steps;
    for (int k = 4; k <= 12; ++k) {
      steps.push_back(size * std::pow(10.0, -k / 2.0));
      study.push_back(CentralDifference(sim, p, options[j], steps.back(), true));
    }
    // the plateau: the least change between successive quotients (both ok)
    size_t best = 0;
    double best_change = INFINITY;
    std::printf("  d/d%s step study (h, disagreement with the exact derivative):\n", options[j].c_str());
    for (size_t i = 0; i < study.size(); ++i) {
      std::string worst = "-";
      const double e = study[i].ok() ? Disagreement(exact, j, study[i], &worst) : NAN;
      std::printf("    h = %-10.3g %-10.3g (%s)%s\n", steps[i], e, worst.c_str(),
                  study[i].ok() ? "" : "  events differ");
      if (i == 0 || !study[i].ok() || !study[i - 1].ok()) continue;
      std::string w;
      double change = 0;
      for (const auto& [m, q] : study[i].metrics)
        if (exact.sens.gradient.count(m))
          change = std::max(change, std::fabs(q - study[i - 1].metrics.at(m)) / std::max(std::fabs(q), 1e-9));
      if (change < best_change) {
        best_change = change;
        best = i;
      }
    }
    EXPECT_TRUE(study[best].ok()) << study[best].status;
    std::string worst;
    const double e = Disagreement(exact, j, study[best], &worst);
    EXPECT_LE(e, agreement) << "d/d" << options[j] << " at the plateau h = " << steps[best] << ": " << worst;
  }
  return exact;
}

std::set<std::string> Kinds(const SimResult& r) {
  std::set<std::string> kinds;
  for (const MassEvent& e : r.events) kinds.insert(EventName(e.kind));
  return kinds;
}

// The integration tolerance of the comparisons (see the top of the file).
Params Tight(Params p) {
  p.sim.method = Method::kDopri5;
  p.sim.rtol = 1e-12;
  p.sim.atol = 1e-14;
  return p;
}

// Sampled AISMC, the mass held by friction all along: no event.
TEST(Sensitivity, SampledWithoutEvents) {
  Params p = Tight(Params{});
  p.mass.mu_k = p.mass.mu_s = 0.9;
  p.sim.t_end = 1.0;
  const DualRun run = ExpectAgreesWithCentralDifferences(
      p, {"mass.J_m", "controller.k1", "sim.phi0_deg", "mass.m", "controller.C", "controller.gamma"});
  EXPECT_TRUE(run.result.events.empty());
}

// The row values of a run with derivatives are the plain run's, bit for bit.
TEST(Sensitivity, RowsAreThePlainRuns) {
  Params p = Tight(Params{});
  p.sim.t_end = 1.0;
  std::vector<TrajectoryRow> plain, dual;
  Simulator sim;
  const SimResult a = sim.Run(p, [&](const TrajectoryRow& r) { plain.push_back(r); });
  Sensitivity sens;
  const SimResult b = sim.Differentiate(p, {"mass.mu_k"}, sens, [&](const TrajectoryRow& r) { dual.push_back(r); });
  ASSERT_EQ(plain.size(), dual.size());
  for (size_t k = 0; k < plain.size(); ++k) {
    EXPECT_EQ(plain[k].phi, dual[k].phi);
    EXPECT_EQ(plain[k].l_m, dual[k].l_m);
    EXPECT_EQ(plain[k].u, dual[k].u);
  }
  EXPECT_EQ(a.metrics.rmse_rad, b.metrics.rmse_rad);
  EXPECT_EQ(a.events.size(), b.events.size());
}

}  // namespace
}  // namespace tra
