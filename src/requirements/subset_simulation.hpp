// Subset simulation (Au and Beck, "Estimation of small failure probabilities
// in high dimensions by subset simulation", Probabilistic Engineering
// Mechanics 16, 2001): the probability of a rare event P(g(X) < 0), X a
// vector of independent standard normals (the caller maps them to its
// inputs), as a product of larger conditional probabilities.
//
// Level 0 draws N samples of X. Each level sorts its samples by g; while
// fewer than N p0 of them have g < 0, the N p0 lowest become the seeds of the
// next level, its threshold b the largest g among them, and the next level's
// N samples are N p0 Markov chains of 1/p0 states each, the seed first,
// distributed as X given g(X) <= b: modified Metropolis, component by
// component (candidate x_k + sigma z, z standard normal, taken with
// probability min(1, phi(candidate) / phi(x_k)); the new point replaces the
// chain's state when g(new point) <= b). The estimate is
//
//     P = p0^m * n_F / N
//
// after m intermediate levels, n_F the samples of the last level with g < 0.
// Its coefficient of variation is Au and Beck's estimate
//
//     delta^2 = sum over levels l of (1 - P_l) / (N P_l) * (1 + gamma_l)
//
// with P_l the level's conditional probability (p0, or n_F / N for the last)
// and gamma_l = 2 sum_{k=1}^{Ns-1} (1 - k/Ns) rho_l(k) the correlation factor
// of its chains (Ns = 1/p0 states each; gamma_0 = 0 for the independent
// samples of level 0), rho_l(k) = R_l(k) / R_l(0) the estimated
// autocorrelation at lag k of the indicator I = [sample in the next level]:
//
//     R_l(k) = 1 / (N - k N p0) * sum over chains of sum_{s} I_s I_{s+k} - P_l^2,
//     R_l(0) = P_l (1 - P_l).
//
// The sum treats the levels' estimates as uncorrelated, as Au and Beck do.
#pragma once

#include <functional>
#include <limits>
#include <vector>

#include "base/normal_stream.hpp"

namespace tra::requirements {

struct SubsetSimulationOptions {
  /// p0, the conditional probability of each intermediate level, in (0, 0.5].
  double level_probability = 0.1;
  /// N, the samples of each level: N p0 chains of 1/p0 states, so N p0 must
  /// be a whole number that divides N.
  long samples_per_level = 1000;
  /// Levels at most, level 0 (plain Monte Carlo) included, >= 1: the
  /// smallest probability reached is about p0^(max_levels - 1) / N.
  int max_levels = 12;
  /// sigma of the component-wise proposal x_k + sigma z, > 0.
  double proposal_std = 1.0;

  /// @throws std::invalid_argument "subset simulation: FIELD must be RULE, is VALUE"
  void Validate() const;
};

/// One level of a subset simulation.
struct SubsetLevel {
  /// b: the next level's region g(x) <= b; 0 for the last level (its event is g(x) < 0).
  double threshold = std::numeric_limits<double>::quiet_NaN();
  /// P_l: p0 for an intermediate level, n_F / N for the last.
  double probability = std::numeric_limits<double>::quiet_NaN();
  /// gamma_l, the chains' correlation factor (0 for level 0).
  double gamma = std::numeric_limits<double>::quiet_NaN();
  /// Fraction of the chains' moves that went to a new point (NaN for level 0).
  double acceptance = std::numeric_limits<double>::quiet_NaN();
  /// Evaluations of g made to draw this level's samples.
  long evaluations = 0;
};

struct SubsetSimulationResult {
  /// False when max_levels ran out before N p0 samples of a level had
  /// g < 0: the estimate then rests on fewer failures (or none: P = 0).
  bool converged = false;
  /// The estimate of P(g(X) < 0).
  double probability = std::numeric_limits<double>::quiet_NaN();
  /// Its coefficient of variation, Au and Beck's estimate (+inf when P = 0).
  double cov = std::numeric_limits<double>::quiet_NaN();
  /// Evaluations of g in all (a chain's candidate equal to its state, every
  /// component refused, is not evaluated).
  long evaluations = 0;
  /// The intermediate thresholds b_1 >= b_2 >= ... (each >= 0).
  std::vector<double> thresholds;
  /// Every level, level 0 first.
  std::vector<SubsetLevel> levels;
};

/// g at one point x (`dimension` standard normal coordinates). Infinite values are allowed, NaN is not.
using LimitState = std::function<double(const std::vector<double>& x)>;
/// g at each point of a batch, one value per point in order. The points of a
/// batch are independent of each other's values, so a caller may evaluate
/// them in parallel; the result does not depend on how.
using LimitStateOfBatch = std::function<std::vector<double>(const std::vector<std::vector<double>>& points)>;

/// Estimates P(g(X) < 0), drawing every random number from `random` in a
/// fixed order (so a seed gives the same result on every platform).
/// @throws std::invalid_argument for invalid options, dimension < 1, or a g
/// that returns NaN (or, batched, a count of values other than the points').
SubsetSimulationResult SubsetSimulation(const LimitState& g, int dimension, const SubsetSimulationOptions& options,
                                        NormalStream& random);
/// The same with g evaluated a batch at a time: level 0's N points, then
/// one candidate per chain for each step of the chains.
SubsetSimulationResult SubsetSimulationOfBatches(const LimitStateOfBatch& g, int dimension,
                                                 const SubsetSimulationOptions& options, NormalStream& random);

}  // namespace tra::requirements
