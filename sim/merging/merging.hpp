// Merging of gas particles in gravitationally unresolved clumps (the paper's method, whose
// details are lost; our scheme is documented in docs/merging.md).
//
// At a synchronisation point, cold dense gas particles whose smoothing length has fallen
// below a multiple of the gas softening are merged in pairs with their nearest eligible
// neighbour, so that SPH resolution stops at the gravitational resolution. A merge
// conserves mass, linear momentum and the centre of mass exactly; the kinetic energy of the
// pair's relative motion goes into heat by default (so kinetic + thermal energy is
// conserved); the spin angular momentum of the pair is lost and logged.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "frame.hpp"
#include "octree.hpp"
#include "params.hpp"
#include "particles.hpp"

namespace protogal {

struct MergingParams {
  bool enabled = false;
  double h_over_softening = 1.0;   ///< eligible when h < this times the gas softening
  double density_min = 0;          ///< ... and rho above this (internal units; 0: any)
  double T_max = 3e4;              ///< ... and T below this [K]
  double max_mass_factor = 4;      ///< merged mass at most this times the initial gas particle mass
  bool heat_internal_kinetic = true;

  static void declare(Parameters& p);
  static MergingParams from(const Parameters& p);
};

struct MergeRecord {
  uint64_t survivor = 0, absorbed = 0;
  double survivor_mass = 0, absorbed_mass = 0;  ///< before the merge
  double kinetic_to_heat = 0;  ///< kinetic energy of the relative motion (heat, or lost)
  double spin_lost = 0;        ///< |angular momentum about the pair's centre of mass|
};

/// Merges particle j into particle i (both gas): i becomes the pair's centre of mass with
/// the pair's momentum; u absorbs the relative kinetic energy when `heat` is set, with the
/// physical relative velocity of the frame. In a periodic box of side `box` the pair is
/// taken at its nearest images and the merged particle put back inside the box.
MergeRecord merge_pair(ParticleStore& p, uint32_t i, uint32_t j, bool heat, const Frame& frame = Frame{},
                       double box = 0);

/// Whether gas particle i may take part in a merge at all (merge_gas pairs only such
/// particles): h below h_over_softening times the gas softening, rho above density_min, the
/// mass below max_mass_factor times `reference_mass`, T below T_max.
bool may_merge(const ParticleStore& p, size_t i, const MergingParams& prm, const Frame& frame, double reference_mass,
               const std::function<double(double u)>& temperature);

/// Finds and merges pairs among the gas particles (the tree must hold their current
/// positions and smoothing lengths). Absorbed particles are marked in `drop` (sized to the
/// store); the store itself is compacted by the caller. Deterministic (serial, in order
/// of increasing h, then index).
std::vector<MergeRecord> merge_gas(ParticleStore& p, const Octree& tree, const MergingParams& prm,
                                   const Frame& frame, double reference_mass,
                                   const std::function<double(double u)>& temperature, std::vector<uint8_t>& drop);

/// A candidate paired (`used`) or done without a partner, for the other processes that hold it.
struct PairingUpdate {
  uint32_t candidate = 0;  ///< index in the candidates' store
  uint8_t used = 0;
};
/// One round's exchange between processes: replaces this process's updates with the
/// others' (for the candidates it holds), given whether this process has candidates of its
/// own undecided; returns whether any process has.
using PairingRound = std::function<bool(std::vector<PairingUpdate>& updates, bool undecided)>;

/// merge_gas's pairing among `p`, a store of gas that may all merge (the tree over it), on
/// several processes: candidate i is this process's when own[i], else a copy of another
/// process's, which that process pairs. Candidates are taken in merge_gas's order (h, then
/// index, so the index must follow the order of one process's store); one is paired once
/// every candidate before it within 4h of it is decided, as only those can have taken one of
/// its neighbours, so the pairs are those of one process over the same gas. `round` runs
/// between the rounds. Returns the records of the pairs this process made, and in `proposer`
/// the candidate whose search found each.
std::vector<MergeRecord> merge_candidates(ParticleStore& p, const Octree& tree, const std::vector<uint8_t>& own,
                                          const MergingParams& prm, const Frame& frame, double reference_mass,
                                          const PairingRound& round, std::vector<uint8_t>& drop,
                                          std::vector<uint32_t>& proposer);

}  // namespace protogal
