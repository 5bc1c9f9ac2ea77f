// The minimum-image rule of a periodic box of side `box` (0: isolated, where both are the
// identity): one rule for the tree walks, SPH pairs, merging, TreePM and friends-of-friends.
#pragma once
#include <cmath>

namespace protogal {

/// The separation d moved to its nearest image, |d| <= box / 2.
template <class T>
inline T nearest_image(T d, T box) {
  return box > 0 ? d - box * std::nearbyint(d / box) : d;
}

/// The coordinate x moved into [0, box).
inline double into_box(double x, double box) {
  if (!(box > 0)) return x;
  const double y = x - box * std::floor(x / box);
  return y < box ? y : 0.0;  // x just below a multiple of box rounds up to box
}

}  // namespace protogal
