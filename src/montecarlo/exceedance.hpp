// Exceedance curves: P(X > x) of a metric over x, from the quantile
// sketch of its values, with a pointwise Wilson band. Read at x, the curve
// is the failure probability of the requirement `metric > x`, so one curve
// shows every threshold a designer could have chosen, not just one.
#pragma once

#include <cstdint>
#include <vector>

#include "montecarlo/stats.hpp"

namespace tra::montecarlo {

struct ExceedancePoint {
  double x = 0;           ///< the threshold
  std::uint64_t above = 0;  ///< runs with a value > x (or counted as exceeding)
  double p = 0;           ///< above / n
  double lo = 0, hi = 0;  ///< 95 % Wilson interval of p
};

/// The curve at both ends of every occupied bin of `sketch` (within the
/// sketch's relative accuracy the bin holds one value): at a bin's low end
/// the runs above include the bin, at its high end they do not.
/// `always_above` runs (e.g. faults, which fail every requirement) are added
/// to the count and to n at every x. Empty if n = 0.
std::vector<ExceedancePoint> ExceedanceCurve(const QuantileSketch& sketch, std::uint64_t always_above = 0,
                                             double z = kZ95);

/// The curve's value at x: the fraction of the n values (plus always_above)
/// above x, as the last point with point.x <= x gives it (1 below every value).
double ExceedanceAt(const std::vector<ExceedancePoint>& curve, double x);

}  // namespace tra::montecarlo
