// Gravitational softening with the cubic-spline kernel (Hernquist & Katz 1989, ApJS 70, 419;
// the same spline as SPH). The force is exactly Newtonian beyond the support radius h;
// with h = 2.8 eps the potential at r = 0 equals a Plummer sphere's of length eps
// (-G m / eps), which is why eps is quoted as the "Plummer-equivalent" softening
// (GADGET's convention; h is "2 eps" in HK89's notation with their eps = h / 2).
#pragma once
#include <cmath>

namespace protogal {

/// Spline support radius h for a Plummer-equivalent softening eps.
inline constexpr double kSplineSupportPerPlummer = 2.8;

/// Pair interaction for separation r2 = r^2 and support h (> 0) for a unit mass and G = 1:
/// returns the potential phi and sets `force_over_r` so that a = -force_over_r * dx
/// (dx from the source to the target).
template <class T>
inline T spline_potential_force(T r2, T h, T& force_over_r) {
  const T r = std::sqrt(r2);
  if (r >= h) {
    const T rinv = T(1) / r;
    force_over_r = rinv * rinv * rinv;
    return -rinv;
  }
  const T hinv = T(1) / h;
  const T u = r * hinv;
  const T hinv3 = hinv * hinv * hinv;
  if (u < T(0.5)) {
    force_over_r = hinv3 * (T(10.666666666666667) + u * u * (T(32.0) * u - T(38.4)));
    return hinv * (T(-2.8) + u * u * (T(5.333333333333333) + u * u * (T(6.4) * u - T(9.6))));
  }
  force_over_r = hinv3 * (T(21.333333333333333) - T(48.0) * u + T(38.4) * u * u -
                          T(10.666666666666667) * u * u * u - T(0.066666666666666667) / (u * u * u));
  return hinv * (T(-3.2) + T(0.066666666666666667) / u +
                 u * u * (T(10.666666666666667) + u * (T(-16.0) + u * (T(9.6) - T(2.1333333333333333) * u))));
}

}  // namespace protogal
