// The lanes' kernels in avx512f (compiled with its flags: src/CMakeLists.txt).
#include "sim/lanes/simd.hpp"

namespace tra::lanes {

using Vavx512 = xsimd::batch<double, xsimd::avx512f>;

StepKernel Avx512Kernel(int width) {
  constexpr int kSize = static_cast<int>(Vavx512::size);
  switch (width / kSize) {
    case 1: return &Kernel<Vavx512, 1>::Step;
    case 2: return &Kernel<Vavx512, 2>::Step;
    case 4: return &Kernel<Vavx512, 4>::Step;
    default: return nullptr;
  }
}

}  // namespace tra::lanes
