// sin and cos of angles that move little from one call to the next: the
// stages of an explicit Runge-Kutta step, about 1 ms apart in time.
//
// From the Taylor expansion about a centre phi_c whose sin and cos are libm's,
//   sin(phi_c + d) = s_c C(d) + c_c S(d),  cos(phi_c + d) = c_c C(d) - s_c S(d),
// with C and S the Taylor polynomials of cos and sin to degree 6 and 7. For
// |d| <= kRadius their truncation errors are below d^8 / 8! = 2.3e-17, a tenth
// of the spacing of doubles near 1, so the values agree with libm's to a few
// units in the last place of 1 (tests/sim/near_angle_test.cpp). An angle
// farther from the centre than kRadius becomes the centre (two libm calls).
// Two short polynomials (Estrin's scheme) replace two libm calls, and they
// are on the chain of dependent operations that sets a step's time: each
// stage's field needs the angle of the stage before.
#pragma once

#include <cmath>
#include <limits>
#include <type_traits>

#include "model/plant.hpp"
#include "sim/dual.hpp"

namespace tra {

/// The Taylor polynomials of the expansion: c = C(d), s = S(d) for the offset d from the centre, for any
/// type with + - * by doubles (a double, a Dual, the lanes' vectors of src/sim/lanes). Estrin's scheme:
/// two products fewer on the dependent chain than Horner's.
template <class T>
void NearPolynomials(const T& d, T& c, T& s) {
  const T d2 = d * d, d4 = d2 * d2;
  c = (1.0 - 0.5 * d2) + d4 * (1.0 / 24 - d2 * (1.0 / 720));
  s = d * ((1.0 - d2 * (1.0 / 6)) + d4 * (1.0 / 120 - d2 * (1.0 / 5040)));
}

class NearAngles {
 public:
  static constexpr double kRadius = 1.0 / 32;

  /// sin and cos of phi (a double, or a Dual: the centre is chosen by the
  /// value, the expansion about it carries the derivatives).
  template <class T>
  AngleT<T> Of(const T& phi) {
    const T d = phi - centre_.phi;
    if (!(std::fabs(Real(d)) <= kRadius)) {  // also the first call: the centre is NaN
      if constexpr (std::is_same_v<T, double>) {
        centre_ = Angle(phi);
        return centre_;
      } else {
        centre_ = Angle(Real(phi));
        return AngleT<T>(phi);
      }
    }
    if constexpr (!std::is_same_v<T, double>) {
      // The values as for a double; the derivatives by the chain rule with
      // those values (sin' = cos, cos' = -sin), which differ from the
      // polynomials' own derivatives by the truncation, below 3e-15.
      const AngleT<double> v = Of(Real(phi));
      AngleT<T> a;
      a.phi = phi;
      a.sin = phi.Chain(v.sin, v.cos);
      a.cos = phi.Chain(v.cos, -v.sin);
      return a;
    }
    T c, s;
    NearPolynomials(d, c, s);
    AngleT<T> a;
    a.phi = phi;
    a.sin = centre_.sin * c + centre_.cos * s;
    a.cos = centre_.cos * c - centre_.sin * s;
    return a;
  }
  /// The angle the last values were expanded about, with its sin and cos.
  double centre() const { return centre_.phi; }
  const Angle& centre_angle() const { return centre_; }
  /// Continues from a centre left by the same expansion computed elsewhere (the lanes' kernels).
  void SetCentre(const Angle& centre) { centre_ = centre; }

 private:
  Angle centre_{std::numeric_limits<double>::quiet_NaN()};
};

}  // namespace tra
