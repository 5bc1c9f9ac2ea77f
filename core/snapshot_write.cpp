// Writes GADGET-style HDF5 snapshots (our layout: docs/file-formats.md).
#include <cmath>
#include <filesystem>
#include <map>

#include "atomic_file.hpp"
#include "error.hpp"
#include "hdf5_pieces.hpp"
#include "log.hpp"
#include "protogal_version.hpp"
#include "snapshot.hpp"

namespace protogal {

namespace {

namespace fs = std::filesystem;

/// Unit metadata of one dataset: powers of the internal length, mass and velocity units,
/// and GADGET-4's comoving (a) and little-h exponents.
struct FieldUnits {
  double length = 0, mass = 0, velocity = 0, a = 0, h = 0;
  const char* description = "";
};

void write_units(hid_t ds, const FieldUnits& f, const UnitSystem& u) {
  h5::write_attr(ds, "length_scaling", f.length);
  h5::write_attr(ds, "mass_scaling", f.mass);
  h5::write_attr(ds, "velocity_scaling", f.velocity);
  h5::write_attr(ds, "a_scaling", f.a);
  h5::write_attr(ds, "h_scaling", f.h);
  h5::write_attr(ds, "to_cgs", std::pow(u.length_cm, f.length) * std::pow(u.mass_g, f.mass) *
                                   std::pow(u.velocity_cm_per_s, f.velocity));
  h5::write_attr(ds, "Description", std::string(f.description));
}

const FieldUnits kCoordinates{1, 0, 0, 1, -1, "positions (comoving in cosmological runs)"};
const FieldUnits kVelocities{0, 0, 1, 0.5, 0, "velocities (GADGET convention: v_pec/sqrt(a) when comoving)"};
const FieldUnits kMasses{0, 1, 0, 0, -1, "particle masses"};
const FieldUnits kIDs{0, 0, 0, 0, 0, "unique particle identifiers"};
const FieldUnits kPotential{0, 0, 2, -1, 0, "gravitational potential per unit mass"};
const FieldUnits kAcceleration{-1, 0, 2, 0, 0, "gravitational and hydrodynamic acceleration"};
const FieldUnits kInternalEnergy{0, 0, 2, 0, 0, "specific internal energy"};
const FieldUnits kDensity{-3, 1, 0, -3, 2, "SPH density (comoving in cosmological runs)"};
const FieldUnits kSmoothingLength{1, 0, 0, 1, -1, "SPH smoothing length (kernel support 2h)"};

void write_config_group(hid_t file) {
  h5::Handle g = h5::create_group(file, "Config");
  h5::write_attr(g.get(), "PROTOGAL_VERSION", std::string(build::version));
  h5::write_attr(g.get(), "BUILD_TYPE", std::string(build::build_type));
  h5::write_attr(g.get(), "OPENMP", int32_t(build::openmp));
  h5::write_attr(g.get(), "DOUBLEPRECISION", int32_t(1));
}

}  // namespace

void write_parameters_group(hid_t file, const Snapshot& snap, const Parameters* params) {
  h5::Handle g = h5::create_group(file, "Parameters");
  const auto& h = snap.header;
  // GADGET names first: pynbody takes the cosmology and units from /Parameters when it exists.
  h5::write_attr(g.get(), "Omega0", h.cosmology.omega0);
  h5::write_attr(g.get(), "OmegaLambda", h.cosmology.omega_lambda);
  h5::write_attr(g.get(), "OmegaBaryon", h.cosmology.omega_baryon);
  h5::write_attr(g.get(), "HubbleParam", h.cosmology.hubble_param);
  h5::write_attr(g.get(), "BoxSize", h.box_size);
  h5::write_attr(g.get(), "ComovingIntegrationOn", int32_t(h.comoving ? 1 : 0));
  h5::write_attr(g.get(), "UnitLength_in_cm", h.units.length_cm);
  h5::write_attr(g.get(), "UnitMass_in_g", h.units.mass_g);
  h5::write_attr(g.get(), "UnitVelocity_in_cm_per_s", h.units.velocity_cm_per_s);
  h5::write_attr(g.get(), "GravityConstantInternal", h.units.G);
  if (!params) return;
  for (const auto& e : params->entries()) {
    const std::string name = e.spec.section + ":" + e.spec.key;
    std::visit(
        [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, double>) h5::write_attr(g.get(), name, v);
          else if constexpr (std::is_same_v<T, long long>) h5::write_attr(g.get(), name, int64_t(v));
          else if constexpr (std::is_same_v<T, bool>) h5::write_attr(g.get(), name, int32_t(v ? 1 : 0));
          else h5::write_attr(g.get(), name, v);
        },
        e.value);
  }
  if (!params->source_file().empty())
    h5::write_attr(g.get(), "ParameterFile", params->source_file());
}

namespace {

void write_header(hid_t file, const Snapshot& snap, const std::array<uint64_t, num_types>& counts,
                  const std::array<uint64_t, num_types>& totals, int files) {
  h5::Handle hdr = h5::create_group(file, "Header");
  const auto& h = snap.header;
  std::vector<uint32_t> low(num_types), high(num_types);
  for (int t = 0; t < num_types; ++t) {
    low[t] = static_cast<uint32_t>(totals[t] & 0xffffffffu);
    high[t] = static_cast<uint32_t>(totals[t] >> 32);
  }
  h5::write_attr(hdr.get(), "NumPart_ThisFile", std::vector<uint64_t>(counts.begin(), counts.end()));
  h5::write_attr(hdr.get(), "NumPart_Total", low);
  h5::write_attr(hdr.get(), "NumPart_Total_HighWord", high);
  h5::write_attr(hdr.get(), "MassTable", std::vector<double>(num_types, 0.0));
  h5::write_attr(hdr.get(), "Time", h.time);
  h5::write_attr(hdr.get(), "Redshift", h.redshift);
  h5::write_attr(hdr.get(), "BoxSize", h.box_size);
  h5::write_attr(hdr.get(), "NumFilesPerSnapshot", int32_t(files));
  h5::write_attr(hdr.get(), "Omega0", h.cosmology.omega0);
  h5::write_attr(hdr.get(), "OmegaLambda", h.cosmology.omega_lambda);
  h5::write_attr(hdr.get(), "OmegaBaryon", h.cosmology.omega_baryon);
  h5::write_attr(hdr.get(), "HubbleParam", h.cosmology.hubble_param);
  for (const char* flag : {"Flag_Sfr", "Flag_Cooling", "Flag_Feedback", "Flag_StellarAge",
                           "Flag_Metals", "Flag_Entropy_ICs", "Flag_IC_Info"})
    h5::write_attr(hdr.get(), flag, int32_t(0));
  h5::write_attr(hdr.get(), "Flag_DoublePrecision", int32_t(1));
  h5::write_attr(hdr.get(), "Code", std::string("protogal"));
  h5::write_attr(hdr.get(), "Git_commit", std::string(build::git_commit));
  h5::write_attr(hdr.get(), "Git_date", std::string(build::git_date));
}

/// The particle groups into `file` (rank 0's; -1 on the others, which only send theirs).
void write_particle_groups(hid_t file, const Snapshot& snap, const std::array<uint64_t, num_types>& counts,
                           const std::array<uint64_t, num_types>& in_file, bool extra_fields,
                           const ProcessGroup& processes, double velocity_divisor) {
  const auto& p = snap.particles;
  const auto& u = snap.header.units;
  size_t begin = 0;
  for (int t = 0; t < num_types; ++t) {
    const size_t n = counts[t];
    if (in_file[t] == 0) continue;
    h5::Handle g;
    if (processes.is_root()) g = h5::create_group(file, "PartType" + std::to_string(t));
    auto put = [&](const char* name, const auto* mine, size_t ncol, const FieldUnits& f) {
      h5::Handle ds = h5::write_dataset_in_pieces(g.get(), name, mine, n, ncol, processes);
      if (processes.is_root()) write_units(ds.get(), f, u);
    };
    put("Coordinates", packed_doubles(p.pos) + 3 * begin, 3, kCoordinates);
    if (velocity_divisor == 1.0) {
      put("Velocities", packed_doubles(p.vel) + 3 * begin, 3, kVelocities);
    } else {
      std::vector<double> v(3 * n);
      for (size_t k = 0; k < 3 * n; ++k) v[k] = packed_doubles(p.vel)[3 * begin + k] / velocity_divisor;
      put("Velocities", v.data(), 3, kVelocities);
    }
    put("ParticleIDs", p.id.data() + begin, 1, kIDs);
    put("Masses", p.mass.data() + begin, 1, kMasses);
    if (extra_fields) {
      put("Potential", p.pot.data() + begin, 1, kPotential);
      put("Acceleration", packed_doubles(p.acc) + 3 * begin, 3, kAcceleration);
    }
    if (t == type_gas) {
      put("InternalEnergy", p.internal_energy.data(), 1, kInternalEnergy);
      put("Density", p.density.data(), 1, kDensity);
      put("SmoothingLength", p.smoothing_length.data(), 1, kSmoothingLength);
    }
    begin += n;
  }
}

void write_snapshot_file(const std::string& path, const Snapshot& snap, const Parameters* params,
                         bool extra_fields, const SnapshotSet* set, const ProcessGroup& processes,
                         double velocity_divisor) {
  const auto& p = snap.particles;
  p.check_consistent();
  const auto counts = p.counts();
  // One file of every process's particles, or this process's own file.
  std::array<uint64_t, num_types> in_file = counts;
  if (processes.size() > 1) {
    std::vector<uint64_t> sum(counts.begin(), counts.end());
    processes.sum(sum);
    std::copy(sum.begin(), sum.end(), in_file.begin());
  }
  if (!processes.is_root()) {
    write_particle_groups(-1, snap, counts, in_file, extra_fields, processes, velocity_divisor);
    return;
  }
  AtomicPath out(path);
  {
    h5::Handle file = h5::create_file(out.temp());
    write_header(file.get(), snap, in_file, set ? set->total : in_file, set ? set->files : 1);
    write_particle_groups(file.get(), snap, counts, in_file, extra_fields, processes, velocity_divisor);
    write_parameters_group(file.get(), snap, params);
    write_config_group(file.get());
    h5::finish_file(file);
  }
  out.commit();
}

}  // namespace

void write_snapshot(const std::string& path, const Snapshot& snap, const Parameters* params, bool extra_fields,
                    const SnapshotSet* set, const ProcessGroup* processes, double velocity_divisor) {
  const ProcessGroup alone;
  write_named(path, [&] {
    write_snapshot_file(path, snap, params, extra_fields, set, processes ? *processes : alone, velocity_divisor);
  });
}

}  // namespace protogal
