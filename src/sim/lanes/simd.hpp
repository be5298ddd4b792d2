// VectorOps for xsimd's batches of doubles (sim/lanes/kernel.hpp), for the
// kernels compiled for one instruction set.
#pragma once

#include <xsimd/xsimd.hpp>

#include "sim/lanes/kernel.hpp"

namespace tra::lanes {

template <class A>
struct VectorOps<xsimd::batch<double, A>> {
  using V = xsimd::batch<double, A>;
  static constexpr int kSize = static_cast<int>(V::size);
  static V Load(const double* p) { return V::load_unaligned(p); }
  static void Store(const V& v, double* p) { v.store_unaligned(p); }
  static bool AnyOutside(const V& d) { return xsimd::any(!(xsimd::abs(d) <= V(kNearRadius))); }
  static V IfEqual(const V& m, double value, const V& a, const V& b) { return xsimd::select(m == V(value), a, b); }
  static V Max(const V& a, const V& b) { return xsimd::select(a < b, b, a); }
  static V Abs(const V& a) { return xsimd::abs(a); }
};

}  // namespace tra::lanes
