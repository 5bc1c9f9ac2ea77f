// The rotating collapse of Navarro & White (1993) used in the paper's Sect. 4.3: a cold
// rho ~ 1/r sphere of gas and dark matter on the same profile, in solid-body rotation with
// spin lambda = J |E|^1/2 / (G M^5/2) measured on the realised particles (docs/physics.md#rotating-collapse).
// Units: kpc and 4.71 Myr, with the mass unit that makes G = 1 (1.002e10 Msun, 207.6 km/s).
#pragma once
#include "params.hpp"
#include "snapshot.hpp"
#include "spin.hpp"

namespace protogal {

/// The unit system of the rotating test: length 1 kpc, time 4.71 Myr, G = 1.
UnitSystem rotating_units();

void rotating_declare_params(Parameters& p);
Snapshot rotating_make(const Parameters& p);

}  // namespace protogal
