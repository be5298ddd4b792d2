// The default tolerances from measurement: every scenario of the accuracy
// suite (tests/support/accuracy), run by the simulator with CVODE Adams and
// with sim.method=dopri5 at rtol 1e-6 ... 1e-10 (atol = rtol x kAtolRatio),
// its errors in phi, l_m and the event times against the reference, and its
// CPU time. The default rtol is the loosest setting at which the largest
// error over every scenario and both integrators stays kDefaultMargin below
// the contract (the sampled sign-switching law: below the contract).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "model/params.hpp"
#include "support/accuracy.hpp"

namespace tra::bench {

/// One scenario, one integrator, one tolerance.
struct TolerancePoint {
  std::string scenario;  ///< "sampled/case1_aismc"
  Method method = Method::kAdams;
  double rtol = 0, atol = 0;
  double required_margin = testing::kDefaultMargin;  ///< AccuracyScenario::RequiredMargin
  testing::AccuracyResult accuracy;
  double cpu_seconds = 0;  ///< median CPU time of a metrics-only run
};

/// Over every scenario, for one integrator at one tolerance.
struct ToleranceSummary {
  Method method = Method::kAdams;
  double rtol = 0, atol = 0;
  double phi = 0, l_m = 0, event = 0;        ///< the largest errors [rad, m, s]
  std::string phi_where, l_m_where, event_where;  ///< their scenarios
  /// Smallest contract / error over the scenarios that must keep
  /// kDefaultMargin (0: a run failed), and over those that must keep 1
  /// (the sign-switching law).
  double margin = std::numeric_limits<double>::infinity();
  double sign_margin = std::numeric_limits<double>::infinity();
  std::string margin_where, sign_margin_where;
  int failures = 0;          ///< runs that failed or differ in structure (modes, events)
  double cpu_seconds = 0;    ///< sum over the scenarios of the median CPU time per run
  double case1_cpu_seconds = 0;  ///< sampled Case 1 (AISMC) alone
  /// Every run matches in structure and every scenario keeps its margin.
  bool Meets() const { return failures == 0 && margin >= testing::kDefaultMargin && sign_margin >= 1.0; }
};

struct ToleranceSweep {
  std::vector<double> rtols;
  std::vector<Method> methods;
  std::vector<std::string> scenarios;
  std::vector<TolerancePoint> points;
  double reference_seconds = 0;  ///< time of the reference solves
  double seconds = 0;            ///< time of the whole sweep

  /// One line per (method, rtol), in the order of methods then rtols.
  std::vector<ToleranceSummary> Summaries() const;
  /// The loosest swept rtol at which every scenario keeps its margin with
  /// every method (NaN if none).
  double ChosenRtol() const;
  /// The same for one method alone (NaN if none).
  double LoosestFor(Method method) const;
};

/// @param quick three scenarios and two tolerances (the smoke test).
ToleranceSweep RunToleranceSweep(bool quick, bool verbose);

/// DIR/data/default_tolerance.csv: one line per point.
std::string ToleranceCsv(const ToleranceSweep& sweep);

/// The README's section: the table, the rule, the default it gives and the
/// one the model has.
std::string ToleranceSection(const ToleranceSweep& sweep);

}  // namespace tra::bench
