// SPH kernels. Convention: compact support 2h (Hernquist & Katz 1989, ApJS 70, 419;
// Monaghan & Lattanzio 1985), so h is HK89's smoothing length. GADGET quotes the support
// radius itself as "h": h_GADGET = 2 h_here. Snapshots store SmoothingLength = h (support 2h).
//
// A kernel is a type with static members: `support` (in units of h) and
// `w(q)`, `dw(q)` giving h^3 W and h^4 dW/dr as functions of q = r/h. A Wendland kernel can
// be added as another such type and chosen as a template argument.
#pragma once
#include <algorithm>
#include <cmath>

namespace protogal {

/// The M4 cubic spline: W = (1/(pi h^3)) {1 - 1.5 q^2 + 0.75 q^3 (q < 1); 0.25 (2 - q)^3 (q < 2); 0}.
struct CubicSplineKernel {
  static constexpr double support = 2.0;
  static constexpr const char* name = "cubic spline (M4), support 2h";

  // Branch-free (a select between the two pieces, the outer one clamped to zero beyond
  // q = 2), so that neighbour loops vectorise.
  template <class T>
  static T w(T q) {
    constexpr T norm = T(0.31830988618379067);  // 1/pi
    const T t = std::max(T(2) - q, T(0));
    const T inner = T(1) - T(1.5) * q * q + T(0.75) * q * q * q;
    return norm * (q < T(1) ? inner : T(0.25) * t * t * t);
  }
  /// h^4 dW/dr.
  template <class T>
  static T dw(T q) {
    constexpr T norm = T(0.31830988618379067);
    const T t = std::max(T(2) - q, T(0));
    return norm * (q < T(1) ? T(-3) * q + T(2.25) * q * q : T(-0.75) * t * t);
  }
};

/// W(r, h) and dW/dr for a kernel K.
template <class K, class T>
inline T kernel_w(T r, T h) {
  const T hinv = T(1) / h;
  return K::w(r * hinv) * hinv * hinv * hinv;
}
template <class K, class T>
inline T kernel_dw(T r, T h) {
  const T hinv = T(1) / h;
  const T hinv2 = hinv * hinv;
  return K::dw(r * hinv) * hinv2 * hinv2;
}
/// dW/dr with a precomputed 1/h (the force loop's inner kernel).
template <class K, class T>
inline T kernel_dw_hinv(T r, T hinv) {
  const T hinv2 = hinv * hinv;
  return K::dw(r * hinv) * hinv2 * hinv2;
}
/// dW/dh at fixed r: -(3 W + r dW/dr) / h.
template <class K, class T>
inline T kernel_dwdh(T r, T h) {
  const T hinv = T(1) / h;
  const T q = r * hinv;
  return -(T(3) * K::w(q) + q * K::dw(q)) * hinv * hinv * hinv * hinv;
}

}  // namespace protogal
