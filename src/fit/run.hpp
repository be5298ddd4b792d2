// A whole fit: every combination of the enumerated values, each from every
// start; the local fits' end points grouped into distinct minima, each
// analysed; the best combination chosen by its cost, and whether the data
// tell its minimum from every other.
//
// Distinct minima: the end points, by cost, each either joins a minimum
// already found or starts one. Two points are the same minimum when either
// lies inside the other's 95 % Gauss-Newton intervals in every parameter,
// where a parameter also counts as inside when the two values differ by at
// most 1e-3 of its range (the same answer for any purpose; it also covers a
// parameter without an interval); so two minima are distinct exactly when
// each lies outside the other's intervals.
//
// Uniqueness: with B the best minimum over every combination and s^2 the
// scale of B's intervals (1 with the sigmas given and no misfit, chi2 / dof
// when estimated or scaled, 1 again when no interval could be given), a
// minimum M of any combination is a RIVAL when
//   (chi2_M - chi2_B) / s^2 < chi2_1(0.95) = 3.84:
// the likelihood-ratio test at 95 % does not prefer B (the minima have the
// same number of parameters, and the test of one against the other has one
// degree of freedom). A fit with a rival is NOT UNIQUE: the data do not say
// which of the two (or more) it is, and both are given.
//
// The best minimum of each combination and every rival have their intervals
// checked and profiled (CheckIntervals); the other minima keep unchecked
// Gauss-Newton intervals. A profile that meets a chi2 below its minimum's
// shows that the fit stopped short of it: a local fit from that point joins
// the starts (up to three times per combination), and the new best minimum
// is checked in turn.
#pragma once

#include <functional>
#include <vector>

#include "fit/analysis.hpp"
#include "fit/diagnostics.hpp"
#include "fit/solve.hpp"

namespace tra::fit {

/// One distinct local minimum.
struct Minimum {
  std::vector<double> x;
  std::vector<long> starts;  ///< the local fits that ended in it, the one whose point it is first
  Evaluation at;             ///< at x
  Jacobian jacobian;
  Analysis analysis;
  std::vector<ColumnDiagnostics> diagnostics;  ///< of the residuals, per data column
  bool checked = false;      ///< its intervals were checked against the profile (CheckIntervals)

  double cost() const { return at.cost; }
};

/// The fit of one combination of enumerated values.
struct CombinationFit {
  Assignment assignment;
  std::vector<StartResult> starts;
  long best = -1;                ///< the start with the lowest cost; -1 when none could be evaluated
  Evaluation at_start;           ///< at the problem's start
  std::vector<Minimum> minima;   ///< distinct, the lowest cost first; empty when none could be evaluated

  bool ok() const { return best >= 0 && !minima.empty(); }
  const Minimum& Best() const { return minima.front(); }
  const std::vector<double>& x() const { return Best().x; }
  double cost() const { return ok() ? Best().cost() : kUnset; }
};

/// A minimum the data do not tell from the best one.
struct Rival {
  size_t combination = 0, minimum = 0;  ///< indices into FitOutcome::combinations and its minima
  double delta_chi2 = kUnset;           ///< chi2 - the best's
  double scaled = kUnset;               ///< delta_chi2 / s^2
};

struct Uniqueness {
  bool unique = true;
  double scale = 1;                     ///< s^2 of the comparison
  double threshold = kChi2One95;
  std::vector<Rival> rivals;            ///< by cost
};

struct FitOutcome {
  std::vector<CombinationFit> combinations;
  long best = -1;         ///< the combination with the lowest cost
  Uniqueness uniqueness;
  int threads = 1;
  long evaluations = 0;   ///< cost evaluations, the Jacobians' and the profiles' included
  long simulations = 0;   ///< evaluations x runs per evaluation
  double wall_s = 0;

  const CombinationFit& Best() const { return combinations.at(static_cast<size_t>(best)); }
};

/// Called after each local fit with the number done and the total.
using FitProgress = std::function<void(long done, long total)>;

/// Fits every combination from every start (independent local fits, run
/// `options.threads` at a time; the results do not depend on the thread
/// count), groups the end points into minima and analyses them.
/// @throws SimulationFailure when no start of any combination can be simulated.
FitOutcome RunFit(const Problem& problem, const FitOptions& options, const FitProgress& progress = {});

/// The text of the uniqueness rule, for outputs.
std::string UniquenessRule();

}  // namespace tra::fit
