// The Evrard (1988) adiabatic collapse: a cold gas sphere with rho = M / (2 pi R^2 r)
// (so M(<r) = M r^2 / R^2), G = M = R = 1, u = 0.05 G M / R, at rest (docs/physics.md#evrard-collapse).
#pragma once
#include "params.hpp"
#include "snapshot.hpp"

namespace protogal {

void evrard_declare_params(Parameters& p);
Snapshot evrard_make(const Parameters& p);

}  // namespace protogal
