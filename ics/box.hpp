// A periodic ΛCDM box (issue 16; docs/physics.md#periodic-boxes): N^3 dark-matter particles
// and optionally N^3 gas particles on lattices offset by half a cell, displaced from a
// Gaussian (or fixed-amplitude, or phase-inverted) realisation of the linear field by the
// Zel'dovich approximation or second-order Lagrangian perturbation theory at z_start.
//
// Output units and layout are the CDM sphere's: GADGET's (comoving kpc/h, 1e10 Msun/h, km/s,
// velocities v_pec/sqrt(a)), with BoxSize the side and every position inside [0, BoxSize).
#pragma once
#include "params.hpp"
#include "snapshot.hpp"

namespace protogal {

void box_declare_params(Parameters& p);
Snapshot box_make(const Parameters& p);

}  // namespace protogal
