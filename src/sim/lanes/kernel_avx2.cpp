// The lanes' kernels in avx2 (compiled with its flags: src/CMakeLists.txt).
#include "sim/lanes/simd.hpp"

namespace tra::lanes {

using Vavx2 = xsimd::batch<double, xsimd::avx2>;

StepKernel Avx2Kernel(int width) {
  constexpr int kSize = static_cast<int>(Vavx2::size);
  switch (width / kSize) {
    case 1: return &Kernel<Vavx2, 1>::Step;
    case 2: return &Kernel<Vavx2, 2>::Step;
    case 4: return &Kernel<Vavx2, 4>::Step;
    default: return nullptr;
  }
}

}  // namespace tra::lanes
