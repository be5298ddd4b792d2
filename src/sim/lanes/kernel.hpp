// The stages of one Dormand-Prince attempt on a block of lanes
// (sim/lanes/block.hpp), for a vector type V: double (the portable kernel) or
// an xsimd batch. Included by the kernels' files, each compiled for its
// instruction set with floating-point contraction off (src/CMakeLists.txt):
// every operation below is the scalar code's, in its order.
#pragma once

#include <cmath>
#include <type_traits>

#include "sim/lanes/block.hpp"
#include "sim/near_angle.hpp"

namespace tra::lanes {

// The angle farther than which from its centre the expansion recentres.
constexpr double kNearRadius = NearAngles::kRadius;

template <class V>
struct VectorOps {  // double
  static constexpr int kSize = 1;
  static V Load(const double* p) { return *p; }
  static void Store(const V& v, double* p) { *p = v; }
  static bool AnyOutside(const V& d) { return !(std::fabs(d) <= kNearRadius); }
  static V IfEqual(const V& m, double value, const V& a, const V& b) { return m == value ? a : b; }
  static V Max(const V& a, const V& b) { return a < b ? b : a; }
  static V Abs(const V& a) { return std::fabs(a); }
};

// C vectors of V side by side: the lanes of a block, C V::size at a time, so
// that the independent chains of the chunks interleave.
template <class V, int C>
struct Pack {
  V v[C];
};

#define TRA_PACK_OP(op)                                                              \
  template <class V, int C>                                                          \
  inline Pack<V, C> operator op(const Pack<V, C>& a, const Pack<V, C>& b) {          \
    Pack<V, C> r;                                                                    \
    for (int c = 0; c < C; ++c) r.v[c] = a.v[c] op b.v[c];                           \
    return r;                                                                        \
  }                                                                                  \
  template <class V, int C>                                                          \
  inline Pack<V, C> operator op(double a, const Pack<V, C>& b) {                     \
    Pack<V, C> r;                                                                    \
    for (int c = 0; c < C; ++c) r.v[c] = V(a) op b.v[c];                             \
    return r;                                                                        \
  }                                                                                  \
  template <class V, int C>                                                          \
  inline Pack<V, C> operator op(const Pack<V, C>& a, double b) {                     \
    Pack<V, C> r;                                                                    \
    for (int c = 0; c < C; ++c) r.v[c] = a.v[c] op V(b);                             \
    return r;                                                                        \
  }
TRA_PACK_OP(+)
TRA_PACK_OP(-)
TRA_PACK_OP(*)
TRA_PACK_OP(/)
#undef TRA_PACK_OP

template <class V, int C>
struct Kernel {
  using Ops = VectorOps<V>;
  using P = Pack<V, C>;
  static constexpr int kWidth = Ops::kSize * C;

  static P Load(const double* p) {
    P r;
    for (int c = 0; c < C; ++c) r.v[c] = Ops::Load(p + c * Ops::kSize);
    return r;
  }
  static void Store(const P& x, double* p) {
    for (int c = 0; c < C; ++c) Ops::Store(x.v[c], p + c * Ops::kSize);
  }
  static bool AnyOutside(const P& d) {
    bool any = false;
    for (int c = 0; c < C; ++c) any = any || Ops::AnyOutside(d.v[c]);
    return any;
  }
  // f applied to the vectors c of the packs.
  template <class F, class... Packs>
  static P Each(F f, const Packs&... x) {
    P r;
    for (int c = 0; c < C; ++c) r.v[c] = f(x.v[c]...);
    return r;
  }
  // std::max(a, b) as the standard defines it: b if a < b, else a.
  static P Max(const P& a, const P& b) { return Each([](const V& x, const V& y) { return Ops::Max(x, y); }, a, b); }
  static P Abs(const P& a) { return Each([](const V& x) { return Ops::Abs(x); }, a); }
  static P IfEqual(const P& m, double value, const P& a, const P& b) {
    return Each([value](const V& x, const V& y, const V& z) { return Ops::IfEqual(x, value, y, z); }, m, a, b);
  }

  // The parameters of the block that the field reads, loaded once per attempt.
  struct Field {
    P t_a, q_a, qd_a, accel, base, lag, tau, dist_gain, g, mu_k, motion;
    P centre_phi, centre_sin, centre_cos;
    bool any_lag;
    explicit Field(const StepBlock& b)
        : t_a(Load(b.t_a)),
          q_a(Load(b.q_a)),
          qd_a(Load(b.qd_a)),
          accel(Load(b.accel)),
          base(Load(b.base)),
          lag(Load(b.lag)),
          tau(Load(b.tau)),
          dist_gain(Load(b.dist_gain)),
          g(Load(b.g)),
          mu_k(Load(b.mu_k)),
          motion(Load(b.motion)),
          centre_phi(Load(b.centre_phi)),
          centre_sin(Load(b.centre_sin)),
          centre_cos(Load(b.centre_cos)),
          any_lag(b.any_lag) {}

    // HeldInputT::Q at the stage times t.
    P Q(const P& t) const {
      const P s = t - t_a;
      P q = q_a + s * (qd_a + 0.5 * accel * s);
      if (!any_lag) return q;
      alignas(64) double qv[kWidth], sv[kWidth], lv[kWidth], tv[kWidth];
      Store(q, qv);
      Store(s, sv);
      Store(lag, lv);
      Store(tau, tv);
      for (int j = 0; j < kWidth; ++j) {
        if (lv[j] == 0.0) continue;
        const double x = sv[j] / tv[j];
        qv[j] = qv[j] + lv[j] * tv[j] * tv[j] * (x + std::expm1(-x));
      }
      return Load(qv);
    }

    // NearAngles::Of: the expansion about the centre, or a new centre (libm's sin and cos) for an angle
    // farther than kNearRadius from it.
    void Angle(const P& phi, P& sin, P& cos) {
      const P d = phi - centre_phi;
      P c, s;
      NearPolynomials(d, c, s);
      sin = centre_sin * c + centre_cos * s;
      cos = centre_cos * c - centre_sin * s;
      if (!AnyOutside(d)) return;
      alignas(64) double dv[kWidth], pv[kWidth], sv[kWidth], cv[kWidth], cp[kWidth], cs[kWidth], cc[kWidth];
      Store(d, dv);
      Store(phi, pv);
      Store(sin, sv);
      Store(cos, cv);
      Store(centre_phi, cp);
      Store(centre_sin, cs);
      Store(centre_cos, cc);
      for (int j = 0; j < kWidth; ++j) {
        if (std::fabs(dv[j]) <= kNearRadius) continue;
        cp[j] = pv[j];
        cs[j] = sv[j] = std::sin(pv[j]);
        cc[j] = cv[j] = std::cos(pv[j]);
      }
      sin = Load(sv);
      cos = Load(cv);
      centre_phi = Load(cp);
      centre_sin = Load(cs);
      centre_cos = Load(cc);
    }

    // SampledFieldOf<true> (the explicit form) at time t; the angle's values into phi, sin, cos.
    void Eval(const P& t, const P* x, P* dx, P& phi, P& sin, P& cos) {
      phi = x[0] + Q(t);
      Angle(phi, sin, cos);
      dx[0] = x[1];
      dx[1] = base + (x[2] * dist_gain) * cos;
      // MassAcceleration in each mode, the lane's chosen
      const P plus = g * (sin - mu_k * cos);
      const P minus = g * (sin + mu_k * cos);
      const P free = g * sin - mu_k * g * cos;
      const P a = IfEqual(motion, 1.0, plus, IfEqual(motion, -1.0, minus, IfEqual(motion, 2.0, free, Zero())));
      dx[2] = IfEqual(motion, 0.0, Zero(), x[3]);
      dx[3] = a;
    }
  };
  static P Zero() { return Each([] { return V(0.0); }); }

  // runge_kutta_dopri5::do_step with the error estimate (FSAL, the derivative at t given).
  static void Step(StepBlock& b) {
    // odeint's coefficients, computed as it computes them
    const double a2 = 1.0 / 5, a3 = 3.0 / 10, a4 = 4.0 / 5, a5 = 8.0 / 9;
    const double b21 = 1.0 / 5;
    const double b31 = 3.0 / 40, b32 = 9.0 / 40;
    const double b41 = 44.0 / 45, b42 = -56.0 / 15, b43 = 32.0 / 9;
    const double b51 = 19372.0 / 6561, b52 = -25360.0 / 2187, b53 = 64448.0 / 6561, b54 = -212.0 / 729;
    const double b61 = 9017.0 / 3168, b62 = -355.0 / 33, b63 = 46732.0 / 5247, b64 = 49.0 / 176,
                 b65 = -5103.0 / 18656;
    const double c1 = 35.0 / 384, c3 = 500.0 / 1113, c4 = 125.0 / 192, c5 = -2187.0 / 6784, c6 = 11.0 / 84;
    const double dc1 = c1 - 5179.0 / 57600, dc3 = c3 - 7571.0 / 16695, dc4 = c4 - 393.0 / 640,
                 dc5 = c5 - -92097.0 / 339200, dc6 = c6 - 187.0 / 2100, dc7 = -1.0 / 40;

    Field field(b);
    const P t = Load(b.t), dt = Load(b.h);
    P y[kDim], f[kDim], k2[kDim], k3[kDim], k4[kDim], k5[kDim], k6[kDim], xt[kDim], out[kDim], fo[kDim];
    for (int i = 0; i < kDim; ++i) {
      y[i] = Load(b.y[i]);
      f[i] = Load(b.f[i]);
    }
    P phi, sin, cos;
    {
      const P s1 = dt * b21;
      for (int i = 0; i < kDim; ++i) xt[i] = 1.0 * y[i] + s1 * f[i];
    }
    field.Eval(t + dt * a2, xt, k2, phi, sin, cos);
    {
      const P s1 = dt * b31, s2 = dt * b32;
      for (int i = 0; i < kDim; ++i) xt[i] = 1.0 * y[i] + s1 * f[i] + s2 * k2[i];
    }
    field.Eval(t + dt * a3, xt, k3, phi, sin, cos);
    {
      const P s1 = dt * b41, s2 = dt * b42, s3 = dt * b43;
      for (int i = 0; i < kDim; ++i) xt[i] = 1.0 * y[i] + s1 * f[i] + s2 * k2[i] + s3 * k3[i];
    }
    field.Eval(t + dt * a4, xt, k4, phi, sin, cos);
    {
      const P s1 = dt * b51, s2 = dt * b52, s3 = dt * b53, s4 = dt * b54;
      for (int i = 0; i < kDim; ++i) xt[i] = 1.0 * y[i] + s1 * f[i] + s2 * k2[i] + s3 * k3[i] + s4 * k4[i];
    }
    field.Eval(t + dt * a5, xt, k5, phi, sin, cos);
    {
      const P s1 = dt * b61, s2 = dt * b62, s3 = dt * b63, s4 = dt * b64, s5 = dt * b65;
      for (int i = 0; i < kDim; ++i)
        xt[i] = 1.0 * y[i] + s1 * f[i] + s2 * k2[i] + s3 * k3[i] + s4 * k4[i] + s5 * k5[i];
    }
    field.Eval(t + dt, xt, k6, phi, sin, cos);
    {
      const P s1 = dt * c1, s3 = dt * c3, s4 = dt * c4, s5 = dt * c5, s6 = dt * c6;
      for (int i = 0; i < kDim; ++i)
        out[i] = 1.0 * y[i] + s1 * f[i] + s3 * k3[i] + s4 * k4[i] + s5 * k5[i] + s6 * k6[i];
    }
    field.Eval(t + dt, out, fo, phi, sin, cos);
    {
      const P e1 = dt * dc1, e3 = dt * dc3, e4 = dt * dc4, e5 = dt * dc5, e6 = dt * dc6, e7 = dt * dc7;
      const P rtol = Load(b.rtol), atol = Load(b.atol);
      P sum = Zero();
      for (int i = 0; i < kDim; ++i) {
        const P err = e1 * f[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * fo[i];
        Store(out[i], b.y_new[i]);
        Store(fo[i], b.f_new[i]);
        Store(err, b.err[i]);
        // Dopri5Integrator::ErrorNorm's sum
        const P w = atol + rtol * Max(Abs(y[i]), Abs(out[i]));
        const P e = err / w;
        sum = sum + e * e;
      }
      Store(sum / static_cast<double>(kDim), b.error_mean);
    }
    Store(phi, b.last_phi);
    Store(sin, b.last_sin);
    Store(cos, b.last_cos);
    Store(field.centre_phi, b.centre_phi);
    Store(field.centre_sin, b.centre_sin);
    Store(field.centre_cos, b.centre_cos);
  }
};

}  // namespace tra::lanes
