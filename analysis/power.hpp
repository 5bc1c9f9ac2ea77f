// protogal-power's question of a periodic snapshot: the matter power spectrum P(k) of its
// particles (docs/physics.md#power-spectrum), k in h/Mpc and P in (Mpc/h)^3 for cosmological
// files (Mpc and Mpc^3 otherwise), through physics/mesh.
#pragma once
#include "csv.hpp"
#include "params.hpp"
#include "snapshot.hpp"

namespace protogal {

/// The Power section: mesh, assignment, fold, levels, shot_noise, types.
void power_declare_params(Parameters& p);
/// The spectrum as a table (k, P, shot noise, modes, in physical units named in its comments).
CsvTable snapshot_power(const Parameters& p, const Snapshot& snap, const std::string& source);

}  // namespace protogal
