// Forward-mode derivatives: a value with its first derivatives with respect
// to P parameters, propagated exactly through every arithmetic operation
// (dual numbers). The simulator's generic code (the field, the controller,
// the held input, the integrator's stages) run on Dual<P> gives the value it
// computes for doubles together with the exact derivative of that
// computation; comparisons and branches read the value alone.
#pragma once

#include <array>
#include <cmath>
#include <type_traits>

namespace tra {

template <int P>
struct Dual {
  double v = 0;
  std::array<double, P> d{};

  Dual() = default;
  Dual(double value) : v(value) {}  // NOLINT: a constant is a Dual with no derivative
  Dual(double value, const std::array<double, P>& deriv) : v(value), d(deriv) {}

  Dual& operator+=(const Dual& b) {
    v += b.v;
    for (int i = 0; i < P; ++i) d[i] += b.d[i];
    return *this;
  }
  Dual& operator-=(const Dual& b) {
    v -= b.v;
    for (int i = 0; i < P; ++i) d[i] -= b.d[i];
    return *this;
  }
  Dual& operator*=(const Dual& b) { return *this = *this * b; }
  Dual& operator/=(const Dual& b) { return *this = *this / b; }

  friend Dual operator-(const Dual& a) {
    Dual r;
    r.v = -a.v;
    for (int i = 0; i < P; ++i) r.d[i] = -a.d[i];
    return r;
  }
  friend Dual operator+(const Dual& a, const Dual& b) {
    Dual r;
    r.v = a.v + b.v;
    for (int i = 0; i < P; ++i) r.d[i] = a.d[i] + b.d[i];
    return r;
  }
  friend Dual operator-(const Dual& a, const Dual& b) {
    Dual r;
    r.v = a.v - b.v;
    for (int i = 0; i < P; ++i) r.d[i] = a.d[i] - b.d[i];
    return r;
  }
  friend Dual operator*(const Dual& a, const Dual& b) {
    Dual r;
    r.v = a.v * b.v;
    for (int i = 0; i < P; ++i) r.d[i] = a.d[i] * b.v + a.v * b.d[i];
    return r;
  }
  friend Dual operator/(const Dual& a, const Dual& b) {
    Dual r;
    r.v = a.v / b.v;
    const double inv = 1.0 / b.v;
    for (int i = 0; i < P; ++i) r.d[i] = (a.d[i] - r.v * b.d[i]) * inv;
    return r;
  }
  // With a constant: the same value as the double arithmetic, fewer operations.
  friend Dual operator+(const Dual& a, double b) {
    Dual r = a;
    r.v = a.v + b;
    return r;
  }
  friend Dual operator+(double a, const Dual& b) {
    Dual r = b;
    r.v = a + b.v;
    return r;
  }
  friend Dual operator-(const Dual& a, double b) {
    Dual r = a;
    r.v = a.v - b;
    return r;
  }
  friend Dual operator-(double a, const Dual& b) {
    Dual r;
    r.v = a - b.v;
    for (int i = 0; i < P; ++i) r.d[i] = -b.d[i];
    return r;
  }
  friend Dual operator*(const Dual& a, double b) {
    Dual r;
    r.v = a.v * b;
    for (int i = 0; i < P; ++i) r.d[i] = a.d[i] * b;
    return r;
  }
  friend Dual operator*(double a, const Dual& b) {
    Dual r;
    r.v = a * b.v;
    for (int i = 0; i < P; ++i) r.d[i] = a * b.d[i];
    return r;
  }
  friend Dual operator/(const Dual& a, double b) {
    Dual r;
    r.v = a.v / b;
    for (int i = 0; i < P; ++i) r.d[i] = a.d[i] / b;
    return r;
  }
  friend Dual operator/(double a, const Dual& b) { return Dual(a) / b; }

  // Comparisons read the value: a branch of the computation is taken as the
  // double computation takes it.
  friend bool operator<(const Dual& a, const Dual& b) { return a.v < b.v; }
  friend bool operator>(const Dual& a, const Dual& b) { return a.v > b.v; }
  friend bool operator<=(const Dual& a, const Dual& b) { return a.v <= b.v; }
  friend bool operator>=(const Dual& a, const Dual& b) { return a.v >= b.v; }
  friend bool operator==(const Dual& a, const Dual& b) { return a.v == b.v; }
  friend bool operator!=(const Dual& a, const Dual& b) { return a.v != b.v; }
  friend bool operator<(const Dual& a, double b) { return a.v < b; }
  friend bool operator>(const Dual& a, double b) { return a.v > b; }
  friend bool operator<=(const Dual& a, double b) { return a.v <= b; }
  friend bool operator>=(const Dual& a, double b) { return a.v >= b; }
  friend bool operator==(const Dual& a, double b) { return a.v == b; }
  friend bool operator!=(const Dual& a, double b) { return a.v != b; }
  friend bool operator<(double a, const Dual& b) { return a < b.v; }
  friend bool operator>(double a, const Dual& b) { return a > b.v; }
  friend bool operator<=(double a, const Dual& b) { return a <= b.v; }
  friend bool operator>=(double a, const Dual& b) { return a >= b.v; }

  // A chain rule step: the function's value fv and derivative df at v.
  Dual Chain(double fv, double df) const {
    Dual r;
    r.v = fv;
    for (int i = 0; i < P; ++i) r.d[i] = df * d[i];
    return r;
  }
  friend Dual sin(const Dual& a) { return a.Chain(std::sin(a.v), std::cos(a.v)); }
  friend Dual cos(const Dual& a) { return a.Chain(std::cos(a.v), -std::sin(a.v)); }
  friend Dual exp(const Dual& a) {
    const double e = std::exp(a.v);
    return a.Chain(e, e);
  }
  friend Dual expm1(const Dual& a) { return a.Chain(std::expm1(a.v), std::exp(a.v)); }
  friend Dual sqrt(const Dual& a) {
    const double r = std::sqrt(a.v);
    return a.Chain(r, 0.5 / r);
  }
  // |a|: the derivative of the branch the value is on (+1 at 0, whose
  // non-differentiability the callers that reach it report).
  friend Dual fabs(const Dual& a) { return a.v < 0 ? -a : a; }
  friend Dual fmax(const Dual& a, const Dual& b) { return a.v < b.v ? b : a; }
  friend bool isfinite(const Dual& a) {
    if (!std::isfinite(a.v)) return false;
    for (int i = 0; i < P; ++i)
      if (!std::isfinite(a.d[i])) return false;
    return true;
  }
};

template <class T>
struct IsDual : std::false_type {};
template <int P>
struct IsDual<Dual<P>> : std::true_type {};

/// The value of x.
inline double Real(double x) { return x; }
template <int P>
double Real(const Dual<P>& x) {
  return x.v;
}
/// Whether x and all its derivatives are zero.
inline bool IsZero(double x) { return x == 0.0; }
template <int P>
bool IsZero(const Dual<P>& x) {
  if (x.v != 0.0) return false;
  for (int i = 0; i < P; ++i)
    if (x.d[i] != 0.0) return false;
  return true;
}
/// Whether a and b are the same value with the same derivatives (a == b for
/// doubles, so false for NaN).
inline bool Identical(double a, double b) { return a == b; }
template <int P>
bool Identical(const Dual<P>& a, const Dual<P>& b) {
  return a.v == b.v && a.d == b.d;
}
/// Whether some derivative of x is not zero.
inline bool Varies(double) { return false; }
template <int P>
bool Varies(const Dual<P>& x) {
  for (int i = 0; i < P; ++i)
    if (x.d[i] != 0.0) return true;
  return false;
}

}  // namespace tra
