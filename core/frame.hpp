// The moment of a run as the physics modules see it: static (a = 1, H = 0) or comoving, with
// the softening lengths in use. The integrator's time line makes one before every force
// computation; modules read it and keep nothing of it (docs/physics.md#comoving-runs).
#pragma once
#include <array>

#include "particles.hpp"

namespace protogal {

struct Frame {
  bool comoving = false;
  double a = 1;       ///< scale factor
  double hubble = 0;  ///< H(a), internal units
  /// Plummer-equivalent softening per type, as the tree is built with it (comoving runs:
  /// comoving lengths, under the physical cap).
  std::array<double, num_types> softening{};

  /// Physical relative velocity of a pair from the velocity variable: (w_i - w_j) / a plus
  /// the Hubble flow a H (x_i - x_j). A static frame gives factors 1 and 0.
  double velocity_factor() const { return 1 / a; }
  double hubble_flow() const { return a * hubble; }
  /// The redshift of a comoving frame; -1 (no CMB, no Compton term) in a static one.
  double redshift() const { return comoving ? 1 / a - 1 : -1.0; }
};

}  // namespace protogal
