#include "montecarlo/exceedance.hpp"

namespace tra::montecarlo {

std::vector<ExceedancePoint> ExceedanceCurve(const QuantileSketch& sketch, std::uint64_t always_above, double z) {
  std::vector<ExceedancePoint> curve;
  const std::uint64_t n = sketch.count() + always_above;
  if (n == 0) return curve;
  std::uint64_t above = n;
  auto add = [&](double x) {
    ExceedancePoint point;
    point.x = x;
    point.above = above;
    point.p = static_cast<double>(above) / static_cast<double>(n);
    WilsonInterval(above, n, z, point.lo, point.hi);
    curve.push_back(point);
  };
  for (const auto& bin : sketch.Bins()) {
    add(bin.lo);
    above -= bin.count;
    add(bin.hi);
  }
  return curve;
}

double ExceedanceAt(const std::vector<ExceedancePoint>& curve, double x) {
  if (curve.empty()) return kNaN;
  double p = 1.0;
  for (const auto& point : curve) {
    if (point.x > x) break;
    p = point.p;
  }
  return p;
}

}  // namespace tra::montecarlo
