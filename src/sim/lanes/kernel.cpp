// The choice of a lanes' kernel at run time, and the portable kernel.
#include "sim/lanes/block.hpp"
#include "sim/lanes/kernel.hpp"

namespace tra::lanes {

#if defined(TRA_LANES_X86)
StepKernel Sse2Kernel(int width);
StepKernel Avx2Kernel(int width);
StepKernel Avx512Kernel(int width);
#endif

StepKernel PortableKernelFor(int width) {
  switch (width) {
    case 1: return &Kernel<double, 1>::Step;
    case 2: return &Kernel<double, 2>::Step;
    case 4: return &Kernel<double, 4>::Step;
    case 8: return &Kernel<double, 8>::Step;
    default: return nullptr;
  }
}

namespace {

#if defined(TRA_LANES_X86)
// What the CPU (and the operating system, for the wider registers' state) runs.
bool HasAvx512() { return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"); }
bool HasAvx2() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"); }
#endif

}  // namespace

StepKernel KernelFor(int width, Isa* isa) {
  if (isa) *isa = Isa::kPortable;
#if defined(TRA_LANES_X86)
  __builtin_cpu_init();
  if (width >= 8 && HasAvx512()) {
    if (isa) *isa = Isa::kAvx512;
    return Avx512Kernel(width);
  }
  if (width >= 4 && HasAvx2()) {
    if (isa) *isa = Isa::kAvx2;
    return Avx2Kernel(width);
  }
  if (width >= 2) {
    if (isa) *isa = Isa::kSse2;
    return Sse2Kernel(width);
  }
#endif
  return PortableKernelFor(width);
}

StepKernel KernelIn(Isa isa, int width) {
  switch (isa) {
    case Isa::kPortable: return PortableKernelFor(width);
#if defined(TRA_LANES_X86)
    case Isa::kSse2: return width >= 2 ? Sse2Kernel(width) : nullptr;
    case Isa::kAvx2: return width >= 4 && HasAvx2() ? Avx2Kernel(width) : nullptr;
    case Isa::kAvx512: return width >= 8 && HasAvx512() ? Avx512Kernel(width) : nullptr;
#else
    default: break;
#endif
  }
  return nullptr;
}

int AutoLanes() {
#if defined(TRA_LANES_X86)
  __builtin_cpu_init();
  if (HasAvx512()) return 8;
  if (HasAvx2()) return 4;
  return 2;
#else
  return 1;
#endif
}

const char* IsaName(Isa isa) {
  switch (isa) {
    case Isa::kSse2: return "sse2";
    case Isa::kAvx2: return "avx2";
    case Isa::kAvx512: return "avx512f";
    case Isa::kPortable: break;
  }
  return "portable";
}

}  // namespace tra::lanes
