// The lanes' kernels in sse2 (compiled with its flags: src/CMakeLists.txt).
#include "sim/lanes/simd.hpp"

namespace tra::lanes {

using Vsse2 = xsimd::batch<double, xsimd::sse2>;

StepKernel Sse2Kernel(int width) {
  constexpr int kSize = static_cast<int>(Vsse2::size);
  switch (width / kSize) {
    case 1: return &Kernel<Vsse2, 1>::Step;
    case 2: return &Kernel<Vsse2, 2>::Step;
    case 4: return &Kernel<Vsse2, 4>::Step;
    default: return nullptr;
  }
}

}  // namespace tra::lanes
