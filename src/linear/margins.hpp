// The classical stability margins of a single-input single-output loop
// transfer L (docs/model.md 8): the loop is broken at one point and L has the
// sign that makes 1 + L = 0 the characteristic equation.
#pragma once

#include <optional>
#include <vector>

#include "linear/state_space.hpp"

namespace tra::linear {

/// The margins of L on 0 < w < pi / Ts (sampled) or w > 0 (continuous).
/// A margin that does not exist (no crossing) is empty.
struct Margins {
  /// Upper gain margin: the smallest factor k > 1 with k L(w) = -1 at a phase
  /// crossover (Im L = 0, -1 < Re L < 0), in dB = 20 log10 k; and that w [rad/s].
  std::optional<double> upper_gain_margin_db, upper_phase_crossover;
  /// Lower gain margin: the largest factor k < 1 with k L(w) = -1 (Re L < -1),
  /// in dB (negative): the loop is then only conditionally stable and goes
  /// unstable when its gain falls by that much.
  std::optional<double> lower_gain_margin_db, lower_phase_crossover;
  /// The smallest phase margin 180 + arg L(w) [deg], wrapped to (-180, 180],
  /// over the gain crossovers |L(w)| = 1, and that crossover w [rad/s].
  std::optional<double> phase_margin_deg, gain_crossover;
  /// The smallest extra pure delay [s] that brings L onto -1:
  /// min over the gain crossovers of (phase margin mod 2 pi) / w, and that w.
  std::optional<double> delay_margin_s, delay_margin_crossover;
  /// Sampled loops: the delay margin in samples (delay_margin_s / Ts) and
  /// its fractional part; the smallest whole number of samples of extra delay
  /// that destabilises the loop is the first integer at or above it.
  std::optional<double> delay_margin_samples, delay_margin_fraction;
  /// Ms = max |1 / (1 + L)| and its w [rad/s]; the modulus margin is 1 / Ms.
  double peak_sensitivity = 0.0, peak_sensitivity_frequency = 0.0;
  std::vector<double> gain_crossovers;   ///< every |L| = 1 found [rad/s]
  std::vector<double> phase_crossovers;  ///< every L real negative found [rad/s]
};

/// Where the margins are sought: w from w_min [rad/s] (log-spaced grid of
/// `points`, each crossing then refined to the resolution of w) up to pi / Ts
/// (sampled; the Nyquist frequency itself included, where L is real) or w_max
/// (continuous).
struct FrequencyRange {
  double w_min = 1e-3;
  double w_max = 1e5;  ///< continuous loops only
  int points = 20000;
};

/// The margins of the SISO loop transfer `loop` (1 input, 1 output).
/// @throws std::invalid_argument unless loop is 1 x 1 and the range is valid.
Margins LoopMargins(const StateSpace& loop, const FrequencyRange& range = {});

/// The loop-gain factors k > 0 for which the closed loop of k L is stable, the
/// interval around k = 1: stable for lower < k < upper. lower = 0 when it stays
/// stable down to any gain, upper = infinity when up to any. A loop whose
/// gain is the actuator's effectiveness eta (the plant's input gain l eta) is
/// stable for eta in (eta lower, eta upper).
struct GainRange {
  double lower = 0.0;
  double upper = 0.0;
};

/// The stable gain range of `loop` (1 + L = 0 closes it; its state matrix
/// closed by k L is A - k B C), or empty when the loop is unstable at k = 1.
/// Stability can change only where -1 / k lies on the Nyquist curve: the
/// candidates are -1 / Re L at every phase crossover in `margins` and at
/// w = 0; each boundary is confirmed by the closed-loop eigenvalues on both
/// sides of it, and between the candidates the eigenvalues are checked too
/// (a crossing the frequency grid missed is found by bisection on them).
std::optional<GainRange> StableGainRange(const StateSpace& loop, const Margins& margins);

/// Whether the closed loop of k L is stable (every |z| < 1; continuous: every Re s < 0).
bool ClosedLoopStable(const StateSpace& loop, double k);

/// The log-spaced frequencies [rad/s] of the analysis of `loop` (for figures).
std::vector<double> FrequencyGrid(const StateSpace& loop, const FrequencyRange& range);

}  // namespace tra::linear
