// What the snapshot readers share (not part of the public interface): per-type data read
// from the pieces of a snapshot, the assembly into a store and the checks every format
// gets. snapshot_hdf5.cpp and snapshot_binary.cpp read; snapshot.cpp dispatches.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "snapshot.hpp"

namespace protogal::snapshot_detail {

/// Per-type data read from one file, before the pieces are concatenated.
struct TypeData {
  std::vector<double> pos, vel, mass, pot, acc, u, rho, hsml, ne;
  std::vector<uint64_t> id;
  bool has_pot = false, has_acc = false, has_ne = false;
};

/// Fills the store from per-type data (types in order, gas first), dropping the data as it goes.
void assemble(std::array<TypeData, num_types>&& data, const std::array<uint64_t, num_types>& total,
              Snapshot& snap);
/// Validation shared by every format: finite masses, positions and velocities; unique IDs.
void check_particles(const std::string& path, const ParticleStore& p);

/// Which rows of each type a reader keeps: [begin, end) in the type's order over all pieces.
struct TypeRows {
  std::array<uint64_t, num_types> begin{}, end{};
};

/// GADGET-2/3/4, SWIFT and our own HDF5, single or multi-file, in GADGET's conventions;
/// with `rows`, only those rows of each type (one process's share).
Snapshot read_hdf5_snapshot(const std::string& path, const TypeRows* rows = nullptr);
/// The particles of each type over all pieces, from the headers alone.
std::array<uint64_t, num_types> hdf5_type_totals(const std::string& path);
/// Legacy GADGET binary (SnapFormat 1 and 2, either byte order, single or multi-file).
Snapshot read_gadget_binary(const std::string& path);

}  // namespace protogal::snapshot_detail
