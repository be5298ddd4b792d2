// Validation of an optimisation on a held-out set: the start and the best
// gains simulated on noise seeds the search never saw (and, with uncertain
// inputs, new samples of them), J under the training normalisers, and a
// paired-difference 95 % interval of the per-sample cost change. The
// improvement is "validated" only when that interval lies below zero.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "optimize/objective.hpp"
#include "optimize/problem.hpp"

namespace tra::optimize {

/// The held-out problem of `training`: the same scenarios, gains and bounds,
/// and seeds starting right after the training ones (seed_offset + seeds),
/// so no (scenario, seed) of the training set recurs. Nominal: ceil(samples /
/// scenarios) seeds per scenario; robust: the training's seeds per sample and
/// ceil(samples / (scenarios x seeds)) uncertain samples per scenario, the
/// sampler's indices right after the training ones (draw_offset + draws).
/// @pre samples >= 1.
Problem HeldOutProblem(const Problem& training, long samples);

/// What the held-out set says of the best gains.
struct ValidationResult {
  long samples = 0;             ///< held-out simulations per gain set
  long seeds_per_scenario = 0;
  long draws_per_scenario = 1;          ///< uncertain samples per scenario (1: nominal)
  long first_draw = 0;                  ///< the sampler index of the first held-out uncertain sample
  std::uint64_t first_seed_offset = 0;  ///< held-out seeds are sensor.seed + this, + 1, ...
  double train_J_start = 0, train_J_best = 0;
  double J_start = 0, J_best = 0;  ///< on the held-out set, under the training normalisers
  double mean_difference = 0;      ///< mean over held-out samples of cost(best) - cost(start)
  double ci_low = 0, ci_high = 0;  ///< its paired 95 % Student-t interval
  bool best_feasible = false;      ///< the best gains meet every constraint on the held-out set
  bool validated = false;          ///< ci_high < 0 and best_feasible
  bool held_out = true;            ///< false when a scenario replays a noise file (seeds change nothing)
  Evaluation start, best;          ///< the held-out evaluations
  /// train_J_best - train_J_start minus (J_best - J_start): how much of the fitted gain did not carry over.
  double Shortfall() const { return (J_best - J_start) - (train_J_best - train_J_start); }
};

/// The paired-difference interval: mean and 95 % Student-t interval of b[i] - a[i].
/// @return {mean, low, high}; low = high = mean when there is one pair.
std::vector<double> PairedInterval(const std::vector<double>& a, const std::vector<double>& b);

/// Makes the sample function of a (held-out) problem; empty: its simulations.
using SampleFactory = std::function<SampleFunction(const Problem&)>;

/// Simulates `start` and `best` on HeldOutProblem(training, samples) and compares them.
/// @param normalizers the training start's, so held-out J is on the training scale.
/// @param train_start, train_best the training evaluations of the same gains.
ValidationResult ValidateOnHeldOut(const Problem& training, const ObjectiveSpec& spec, const Normalizers& normalizers,
                                   const Evaluation& train_start, const Evaluation& train_best, long samples,
                                   int threads, const SampleFactory& factory = {});

}  // namespace tra::optimize
