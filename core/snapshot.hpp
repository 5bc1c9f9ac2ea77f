// GADGET-style HDF5 snapshots and initial conditions ("SnapFormat 3"), as read by yt,
// pynbody, GADGET-4 and SWIFT. The layout and its pitfalls are in docs/file-formats.md.
#pragma once
#include <cstdint>
#include <string>

#include "cosmology.hpp"
#include "params.hpp"
#include "particles.hpp"
#include "units.hpp"

namespace protogal {

struct SnapshotHeader {
  double time = 0;          ///< scale factor in comoving runs, otherwise time (internal units)
  double redshift = 0;
  double box_size = 0;      ///< 0 for isolated (vacuum-boundary) runs
  bool comoving = false;
  bool has_cosmology = false;
  Cosmology cosmology;
  UnitSystem units;
  bool units_in_file = false;  ///< set by the reader when the file declared its units
  bool G_in_file = false;      ///< ... and its GravityConstantInternal
};

struct Snapshot {
  SnapshotHeader header;
  ParticleStore particles;
};

/// Writes `snap` to `path` (atomically). `params`, when given, fills /Parameters;
/// `extra_fields` adds Potential and Acceleration.
void write_snapshot(const std::string& path, const Snapshot& snap, const Parameters* params,
                    bool extra_fields = true);

/// The /Parameters group of our files (cosmology and units under GADGET's names, then
/// every parameter as Section:key); also used by the group catalogues. `file` is an hid_t.
void write_parameters_group(int64_t file, const Snapshot& snap, const Parameters* params);

/// Reads a single- or multi-file snapshot. For NumFilesPerSnapshot > 1 pass any piece
/// (`snap_000.0.hdf5`) or the prefix (`snap_000`). Validates counts, shapes, types and
/// unique IDs; throws InputError naming the file and the dataset.
Snapshot read_snapshot(const std::string& path);

}  // namespace protogal
