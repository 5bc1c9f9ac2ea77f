// GADGET-style HDF5 snapshots and initial conditions ("SnapFormat 3"), as read by yt,
// pynbody, GADGET-4 and SWIFT. The layout and its pitfalls are in docs/file-formats.md.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "cosmology.hpp"
#include "params.hpp"
#include "particles.hpp"
#include "units.hpp"

namespace protogal {

class ProcessGroup;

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
  std::string format;          ///< what the reader found: GADGET-HDF5, SWIFT, GADGET binary ...
  std::string units_source;    ///< where the units came from (the file's group, or GADGET's defaults)
};

struct Snapshot {
  SnapshotHeader header;
  ParticleStore particles;
  /// Gas n_e / n_H when the file has it (ElectronAbundance), else empty; analysis only.
  std::vector<double> electron_abundance;
};

/// Physical kpc and M_sun per internal length and mass unit of a snapshot, and its scale
/// factor: GADGET's h-scaled comoving numbers in cosmological files, plain units otherwise.
struct PhysicalScale {
  double a = 1, h = 1;
  double kpc = 1;   ///< physical kpc per internal (comoving) length
  double msun = 1;  ///< M_sun per internal mass
};
PhysicalScale physical_scale(const SnapshotHeader& h);

/// One line for a tool's log: the file's format and where its units came from.
std::string describe_snapshot(const std::string& path, const Snapshot& snap);

/// A file that is one of a multi-file snapshot (GADGET's NumFilesPerSnapshot): `files` in
/// the set, `total` particles of each type in all of them.
struct SnapshotSet {
  int files = 1;
  std::array<uint64_t, num_types> total{};
};

/// Writes `snap` to `path` (atomically). `params`, when given, fills /Parameters;
/// `extra_fields` adds Potential and Acceleration; `set`, when given, makes the file a piece
/// of a multi-file snapshot (GADGET names them BASE.N.hdf5). With `processes` (several), every
/// process calls it with its own particles and rank 0 writes the one file: each type's
/// particles of rank 0, then of rank 1, and so on (core/hdf5_pieces), the header rank 0's.
/// The file's velocities are the store's divided by `velocity_divisor` (a run's velocity
/// variable written in GADGET's convention), converted one type at a time.
void write_snapshot(const std::string& path, const Snapshot& snap, const Parameters* params,
                    bool extra_fields = true, const SnapshotSet* set = nullptr,
                    const ProcessGroup* processes = nullptr, double velocity_divisor = 1.0);

/// The /Parameters group of our files (cosmology and units under GADGET's names, then
/// every parameter as Section:key); also used by the group catalogues. `file` is an hid_t.
void write_parameters_group(int64_t file, const Snapshot& snap, const Parameters* params);

/// Reads a single- or multi-file snapshot. For NumFilesPerSnapshot > 1 pass any piece
/// (`snap_000.0.hdf5`) or the prefix (`snap_000`). Validates counts, shapes, types and
/// unique IDs; throws InputError naming the file and the dataset. Besides our files it
/// reads GADGET-2/3/4 and SWIFT HDF5 and legacy GADGET binary snapshots (SnapFormat 1 and
/// 2, either byte order, single or multi-file), and returns them all in GADGET's
/// conventions: h-scaled comoving units, velocities v_pec/sqrt(a) in cosmological files
/// (SWIFT's h-free lengths, masses and peculiar velocities are converted; its smoothing
/// lengths are turned into ours, support 2h).
Snapshot read_snapshot(const std::string& path);

/// One process's share of a snapshot (issue 15): of each type, a contiguous run of its
/// particles in file order, the runs of processes 0, 1, ... following each other.
struct SnapshotShare {
  Snapshot snap;                              ///< the header, and this share's particles in store order
  std::array<uint64_t, num_types> total{};    ///< particles of each type in the whole snapshot
  std::array<uint64_t, num_types> first{};    ///< of each type, the index within the type of this share's first
  /// The store index that the share's particle i has in the whole snapshot read at once.
  uint64_t whole_index(size_t i) const { return i + shift[snap.particles.type[i]]; }
  /// The whole snapshot as a share of itself.
  static SnapshotShare whole(Snapshot snap);
  /// Sets `shift` from `total`, `first` and the share's own counts.
  void index_types();
  std::array<uint64_t, num_types> shift{};  ///< whole_index(i) - i for each type
};

/// Share `part` of `parts` (0 <= part < parts) of a snapshot: of each type, particles
/// [total * part / parts, total * (part + 1) / parts). HDF5 files read those rows alone;
/// legacy binary files are read whole and cut. The checks of read_snapshot apply (unique
/// IDs within the share).
SnapshotShare read_snapshot_share(const std::string& path, int part, int parts);

/// The Header of any GADGET-style HDF5 file, a snapshot or a group catalogue: time,
/// redshift, box, cosmology and units (from /Parameters or /Units, else GADGET's defaults).
SnapshotHeader read_hdf5_header(const std::string& path);

}  // namespace protogal
