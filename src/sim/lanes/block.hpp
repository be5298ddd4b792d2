// One Dormand-Prince attempt of up to kMaxLanes sampled runs at once: the
// numbers of the runs' stepped states and fields side by side (lane j's at
// index j), and the kernels that compute the attempt's stages for all lanes
// with the arithmetic of the scalar step (src/sim/dopri5_impl.hpp, Boost.Odeint's
// runge_kutta_dopri5) and of the sampled field (src/sim/simulator.cpp,
// SampledFieldOf with the near-angle expansion of src/sim/near_angle.hpp):
// the same operations in the same order, no fused multiply-adds, libm's sin,
// cos and expm1 where the scalar code calls them, so every lane's numbers are
// the scalar run's bit for bit.
#pragma once

namespace tra::lanes {

constexpr int kMaxLanes = 8;
constexpr int kDim = 4;  // (zeta, zeta', l_m, v_m)

struct alignas(64) StepBlock {
  // The attempt: each lane's time and step size.
  alignas(64) double t[kMaxLanes];
  alignas(64) double h[kMaxLanes];
  // The state and its derivative at t.
  alignas(64) double y[kDim][kMaxLanes];
  alignas(64) double f[kDim][kMaxLanes];
  // The held command's piece: q(t) = q_a + s (qd_a + 0.5 accel s), s = t - t_a, plus
  // lag tau^2 (x + expm1(-x)), x = s / tau, when lag is not 0; base the input's part of zeta''.
  alignas(64) double t_a[kMaxLanes];
  alignas(64) double q_a[kMaxLanes];
  alignas(64) double qd_a[kMaxLanes];
  alignas(64) double accel[kMaxLanes];
  alignas(64) double base[kMaxLanes];
  alignas(64) double lag[kMaxLanes];
  alignas(64) double tau[kMaxLanes];
  // f_r = l_m dist_gain cos(phi); the mass's acceleration from g and mu_k in mode `motion`
  // (MassMode::Motion: 0 at rest, +1 / -1 slipping, 2 free).
  alignas(64) double dist_gain[kMaxLanes];
  alignas(64) double g[kMaxLanes];
  alignas(64) double mu_k[kMaxLanes];
  alignas(64) double motion[kMaxLanes];
  // The error control's tolerances.
  alignas(64) double rtol[kMaxLanes];
  alignas(64) double atol[kMaxLanes];
  // The near-angle expansion's centre (its angle, sin and cos): read, and left as the stages leave it.
  alignas(64) double centre_phi[kMaxLanes];
  alignas(64) double centre_sin[kMaxLanes];
  alignas(64) double centre_cos[kMaxLanes];
  bool any_lag = false;  // some lane's lag is not 0

  // Out: the attempt's end, its derivative there and the error estimate.
  alignas(64) double y_new[kDim][kMaxLanes];
  alignas(64) double f_new[kDim][kMaxLanes];
  alignas(64) double err[kDim][kMaxLanes];
  // Out: the mean of the squared weighted errors, (1/4) sum_i (err_i / (atol + rtol max(|y_i|, |y_new_i|)))^2,
  // summed in the order of i (the error norm's square before its root).
  alignas(64) double error_mean[kMaxLanes];
  // Out: the angle of the last field evaluation (at the attempt's end) with its sin and cos.
  alignas(64) double last_phi[kMaxLanes];
  alignas(64) double last_sin[kMaxLanes];
  alignas(64) double last_cos[kMaxLanes];
};

/// Computes one attempt for the first `width` lanes of the block (the kernel's width).
using StepKernel = void (*)(StepBlock& block);

/// The instruction sets a kernel is compiled for.
enum class Isa { kPortable, kSse2, kAvx2, kAvx512 };

/// The kernel for `width` lanes (1, 2, 4 or 8) in the widest instruction set
/// this CPU runs that is not wider than the lanes (the portable kernel when
/// none is compiled in); writes that set into `isa` if given.
StepKernel KernelFor(int width, Isa* isa = nullptr);

/// The portable kernel for `width` lanes (plain doubles, no vector registers).
StepKernel PortableKernelFor(int width);

/// The kernel for `width` lanes in instruction set `isa`; null when it is not
/// compiled in, this CPU does not run it, or its registers are wider than the lanes.
StepKernel KernelIn(Isa isa, int width);

/// sim.lanes = auto: the widest lanes the CPU offers (8 with AVX-512F, 4 with
/// AVX2 and FMA, 2 with SSE2; 1 where no vector kernel is compiled in).
int AutoLanes();

/// "portable", "sse2", "avx2", "avx512f".
const char* IsaName(Isa isa);

}  // namespace tra::lanes
