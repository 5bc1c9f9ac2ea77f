// Gravitational softening with the cubic-spline kernel (Hernquist & Katz 1989, ApJS 70, 419;
// the same spline as SPH). The force is exactly Newtonian beyond the support radius h;
// with h = 2.8 eps the potential at r = 0 equals a Plummer sphere's of length eps
// (-G m / eps), which is why eps is quoted as the "Plummer-equivalent" softening
// (GADGET's convention; h is "2 eps" in HK89's notation with their eps = h / 2).
#pragma once
#include <algorithm>
#include <cmath>

namespace protogal {

/// Spline support radius h for a Plummer-equivalent softening eps.
inline constexpr double kSplineSupportPerPlummer = 2.8;

/// The softened potential of a unit mass, Phi(r) = P(u) / h with u = r / h, and the
/// radial derivatives a tree node's multipoles need inside the support: q1 = P'/u,
/// q2 = q1'/u and q3u2 = u^2 q3 with q3 = q2'/u. In physical units g1 = Phi'/r = q1 / h^3,
/// g2 = g1'/r = q2 / h^5 and r^2 g3 = q3u2 / h^5; beyond the support they are Newtonian
/// (1/u^3, -3/u^5, 15/u^5). Branch-free (selects on clamped arguments, never infinite), so
/// that loops over nodes vectorise.
template <class T>
struct SplineTerms {
  T P, q1, q2, q3u2;
};

template <class T>
inline SplineTerms<T> spline_multipole_terms(T u) {
  const T ui = std::min(u, T(0.5));
  const T u2 = ui * ui;
  const SplineTerms<T> inner{T(-2.8) + u2 * (T(5.333333333333333) + u2 * (T(-9.6) + T(6.4) * ui)),
                             T(10.666666666666667) + u2 * (T(-38.4) + T(32.0) * ui), T(-76.8) + T(96.0) * ui,
                             T(96.0) * ui};
  const T uo = std::min(std::max(u, T(0.5)), T(1.0));
  const T vo = T(1) / uo, vo3 = vo * vo * vo, vo5 = vo3 * vo * vo;
  const SplineTerms<T> outer{
      T(-3.2) + T(0.066666666666666667) * vo +
          uo * uo * (T(10.666666666666667) + uo * (T(-16.0) + uo * (T(9.6) - T(2.1333333333333333) * uo))),
      T(-0.066666666666666667) * vo3 + T(21.333333333333333) + uo * (T(-48.0) + uo * (T(38.4) - T(10.666666666666667) * uo)),
      T(0.2) * vo5 - T(48.0) * vo + T(76.8) - T(32.0) * uo, -vo5 + T(48.0) * vo - T(32.0) * uo};
  const T vn = T(1) / std::max(u, T(1.0)), vn3 = vn * vn * vn, vn5 = vn3 * vn * vn;
  const SplineTerms<T> newton{-vn, vn3, T(-3.0) * vn5, T(15.0) * vn5};
  const bool in = u < T(0.5), out = u < T(1.0);
  return {in ? inner.P : (out ? outer.P : newton.P), in ? inner.q1 : (out ? outer.q1 : newton.q1),
          in ? inner.q2 : (out ? outer.q2 : newton.q2), in ? inner.q3u2 : (out ? outer.q3u2 : newton.q3u2)};
}

/// Pair interaction for separation r2 = r^2 and support h (> 0) for a unit mass and G = 1:
/// returns the potential phi and sets `force_over_r` so that a = -force_over_r * dx
/// (dx from the source to the target). The same spline as the tree's softened multipoles.
template <class T>
inline T spline_potential_force(T r2, T h, T& force_over_r) {
  const T hinv = T(1) / h;
  const SplineTerms<T> s = spline_multipole_terms(std::sqrt(r2) * hinv);
  force_over_r = s.q1 * hinv * hinv * hinv;
  return s.P * hinv;
}

}  // namespace protogal
