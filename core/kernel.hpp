// SPH kernels. Convention: compact support 2h (Hernquist & Katz 1989, ApJS 70, 419;
// Monaghan & Lattanzio 1985), so h is HK89's smoothing length. GADGET quotes the support
// radius itself as "h": h_GADGET = 2 h_here. Snapshots store SmoothingLength = h (support 2h).
//
// A kernel is a type with static members: `support` (in units of h) and
// `w(q)`, `dw(q)` giving h^3 W and h^4 dW/dr as functions of q = r/h. A Wendland kernel can
// be added as another such type and chosen as a template argument.
#pragma once
#include <cmath>

namespace protogal {

/// The M4 cubic spline: W = (1/(pi h^3)) {1 - 1.5 q^2 + 0.75 q^3 (q < 1); 0.25 (2 - q)^3 (q < 2); 0}.
struct CubicSplineKernel {
  static constexpr double support = 2.0;
  static constexpr const char* name = "cubic spline (M4), support 2h";

  template <class T>
  static T w(T q) {
    constexpr T norm = T(0.31830988618379067);  // 1/pi
    if (q < T(1)) return norm * (T(1) - T(1.5) * q * q + T(0.75) * q * q * q);
    if (q < T(2)) {
      const T t = T(2) - q;
      return norm * T(0.25) * t * t * t;
    }
    return T(0);
  }
  /// h^4 dW/dr.
  template <class T>
  static T dw(T q) {
    constexpr T norm = T(0.31830988618379067);
    if (q < T(1)) return norm * (T(-3) * q + T(2.25) * q * q);
    if (q < T(2)) {
      const T t = T(2) - q;
      return norm * T(-0.75) * t * t;
    }
    return T(0);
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
