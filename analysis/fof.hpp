// Friends-of-friends groups (Davis et al. 1985) and GADGET-4-style group catalogues
// (docs/physics.md#friends-of-friends, docs/file-formats.md).
//
// Linking uses the project's octree (every linked particle given the linking length as its
// "SPH support", so the ball queries adapt to clustering) and a concurrent union-find
// (roots linked to the smaller index by compare-and-swap), OpenMP over particles. The
// partition is unique, so the result does not depend on the thread count, nor on the number
// of processes (find_groups on a SnapshotShare). Periodic boxes use the minimum image.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "params.hpp"
#include "processes.hpp"
#include "snapshot.hpp"

namespace protogal {

/// For each point, the smallest index in its friends-of-friends group (linking length l;
/// box > 0: periodic with that side, positions wrapped into [0, box)).
std::vector<uint32_t> fof_roots(const std::vector<Vec3>& pos, double l, double box = 0);

struct FofOptions {
  bool primary_auto = false;                ///< link dark matter (type 1) if the file has it, else gas
  std::array<bool, num_types> primary{};    ///< types that are linked
  std::array<bool, num_types> secondary{};  ///< types attached to their nearest primary within l
  double linking_length = 0;  ///< absolute (internal comoving units); 0: use b
  double b = 0.2;             ///< times the mean interparticle separation of the primaries
  double overdensity = 0;     ///< > 0: only gas with Density / mean gas density above this is linked
  double density_min = 0;     ///< > 0: only gas with Density above this (internal units) is linked
  size_t min_length = 32;     ///< smallest group kept (primaries + secondaries)

  /// The FoF section of a parameter file.
  static void declare(Parameters& p);
  static FofOptions from(const Parameters& p);
  /// The options for one snapshot: FoF:primary_types auto resolved by what it holds
  /// (its particles of each type).
  FofOptions for_snapshot(const std::array<uint64_t, num_types>& counts) const;
};

struct FofGroup {
  std::vector<uint64_t> members;  ///< indices in the whole snapshot's store (by type, then file order)
  std::vector<uint64_t> ids;      ///< their ParticleIDs
  uint64_t len = 0;
  double mass = 0;
  Vec3 pos = Vec3::Zero(), vel = Vec3::Zero();  ///< centre of mass and its velocity (file convention)
  std::array<uint64_t, num_types> len_type{};
  std::array<double, num_types> mass_type{};
};

struct FofCatalogue {
  std::vector<FofGroup> groups;  ///< by decreasing length (then mass, then smallest member ID)
  double linking_length = 0;     ///< as used (internal units)
  uint64_t linked = 0;           ///< particles that took part in the linking
  std::string selection;         ///< what was linked, in words
};

/// Groups of `snap`; InputError when the options need what the file lacks (a cosmology for
/// `b` or `overdensity` in an isolated run without one, gas densities for `overdensity`).
FofCatalogue find_groups(const Snapshot& snap, const FofOptions& opt);
/// The same on R processes, each holding its share: the particles move to the owners of
/// their places on the curve (core/domain), link there with the linked particles near
/// their boxes lent by the others, and group labels are settled between the copies. The
/// catalogue, complete on rank 0 (elsewhere without groups), has the bits of a one-process
/// run for any R. The share is taken by value and its particles are dropped as soon as
/// what FoF needs of them is copied: a share moved in no longer holds the whole snapshot
/// beside the linking.
FofCatalogue find_groups(SnapshotShare share, const FofOptions& opt, const ProcessGroup& processes);


}  // namespace protogal
