// The spin parameter lambda = J |E|^1/2 / (G M^5/2) of a particle set and the solid-body
// rotation that sets it (docs/physics.md#rotating-collapse). Positions and velocities are physical
// (a Hubble flow included for cosmological spheres); J is taken about the centre of mass,
// E = kinetic (relative to the centre-of-mass motion) + thermal + potential, the potential
// with spline softening (Plummer-equivalent eps_gas for gas, eps_dm for the other types), by
// direct summation up to 30000 particles and by the tree gravity of physics/ (theta = 0.5) beyond.
#pragma once
#include "particles.hpp"

namespace protogal {

double spin_parameter(const ParticleStore& p, double G, double eps_gas, double eps_dm);

/// A rotation about the z axis, v -> v + omega z x r, and the spin lambda it gives the set.
struct SolidBodySpin {
  double omega = 0;
  double lambda = 0;
};

/// The rotation that gives spin `lambda` (the axis may pass anywhere: J and E are taken
/// relative to the centre of mass, so a uniform velocity added with the rotation drops out):
/// the smallest omega >= 0 that reaches it, none where the set spins that fast already (or
/// lambda <= 0). The potential is summed once; lambda(omega) is then closed-form, so the spin
/// reached comes with it. Throws InputError when no rotation reaches `lambda` (or the set is unbound).
SolidBodySpin solid_body_spin(const ParticleStore& p, double lambda, double G, double eps_gas, double eps_dm);

}  // namespace protogal
