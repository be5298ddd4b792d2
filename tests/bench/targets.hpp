// The verdicts of the performance targets in reports/performance/README.md
// ("met?" column) and the per-simulation cost of a Monte Carlo command.
#pragma once

#include <cmath>
#include <string>

namespace tra::bench {

/// How a measured figure is compared with a target's limit.
enum class Bound {
  kAtMost,  ///< "at most 3x": figure <= limit
  kUnder,   ///< "under 30 s": figure < limit
};

/// True when `figure` meets `limit`; false for a non-finite figure.
inline bool Meets(double figure, double limit, Bound bound) {
  if (!std::isfinite(figure)) return false;
  return bound == Bound::kAtMost ? figure <= limit : figure < limit;
}

/// The verdict of one figure: "yes", "**no**", or "n/a" when it was not
/// measured (not finite).
inline std::string Verdict(double figure, double limit, Bound bound) {
  if (!std::isfinite(figure)) return "n/a";
  return Meets(figure, limit, bound) ? "yes" : "**no**";
}

/// The verdict of a figure measured by two clocks (wall and thread CPU time):
/// "yes" when both meet the limit, "only by one clock" when one does,
/// "**no**" when neither, "n/a" when the wall figure was not measured.
inline std::string Verdict(double wall, double cpu, double limit, Bound bound) {
  if (!std::isfinite(wall)) return "n/a";
  const bool w = Meets(wall, limit, bound), c = Meets(cpu, limit, bound);
  if (w && c) return "yes";
  return w || c ? "only by one clock" : "**no**";
}

/// Seconds per simulation of a Monte Carlo command that ran `runs` samples
/// with `controllers` controllers each (a run of the default study is two
/// simulations, pid and aismc); the command's other work (its cross-check,
/// start-up, statistics, files) is charged to those simulations. NaN unless
/// both counts are positive and `seconds` is finite.
inline double PerSimulation(double seconds, long runs, int controllers) {
  if (runs <= 0 || controllers <= 0 || !std::isfinite(seconds)) return NAN;
  return seconds / (static_cast<double>(runs) * controllers);
}

}  // namespace tra::bench
