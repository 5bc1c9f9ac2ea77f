#include "snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <regex>

#include "atomic_file.hpp"
#include "error.hpp"
#include "hdf5_util.hpp"
#include "log.hpp"
#include "protogal_version.hpp"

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

template <class V>
std::vector<double> flatten3(const V& v, size_t begin, size_t n) {
  std::vector<double> out(3 * n);
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) out[3 * i + k] = v[begin + i][k];
  return out;
}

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

void write_snapshot(const std::string& path, const Snapshot& snap, const Parameters* params,
                    bool extra_fields) {
  const auto& p = snap.particles;
  p.check_consistent();
  const auto counts = p.counts();
  AtomicPath out(path);
  {
    h5::Handle file = h5::create_file(out.temp());
    {
      h5::Handle hdr = h5::create_group(file.get(), "Header");
      const auto& h = snap.header;
      std::vector<uint32_t> low(num_types), high(num_types);
      for (int t = 0; t < num_types; ++t) {
        low[t] = static_cast<uint32_t>(counts[t] & 0xffffffffu);
        high[t] = static_cast<uint32_t>(counts[t] >> 32);
      }
      h5::write_attr(hdr.get(), "NumPart_ThisFile", std::vector<uint64_t>(counts.begin(), counts.end()));
      h5::write_attr(hdr.get(), "NumPart_Total", low);
      h5::write_attr(hdr.get(), "NumPart_Total_HighWord", high);
      h5::write_attr(hdr.get(), "MassTable", std::vector<double>(num_types, 0.0));
      h5::write_attr(hdr.get(), "Time", h.time);
      h5::write_attr(hdr.get(), "Redshift", h.redshift);
      h5::write_attr(hdr.get(), "BoxSize", h.box_size);
      h5::write_attr(hdr.get(), "NumFilesPerSnapshot", int32_t(1));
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
    size_t begin = 0;
    for (int t = 0; t < num_types; ++t) {
      const size_t n = counts[t];
      if (n == 0) continue;
      h5::Handle g = h5::create_group(file.get(), "PartType" + std::to_string(t));
      const auto& u = snap.header.units;
      write_units(h5::write_dataset(g.get(), "Coordinates", flatten3(p.pos, begin, n).data(), n, 3).get(), kCoordinates, u);
      write_units(h5::write_dataset(g.get(), "Velocities", flatten3(p.vel, begin, n).data(), n, 3).get(), kVelocities, u);
      write_units(h5::write_dataset(g.get(), "ParticleIDs", p.id.data() + begin, n).get(), kIDs, u);
      write_units(h5::write_dataset(g.get(), "Masses", p.mass.data() + begin, n, 1).get(), kMasses, u);
      if (extra_fields) {
        write_units(h5::write_dataset(g.get(), "Potential", p.pot.data() + begin, n, 1).get(), kPotential, u);
        write_units(h5::write_dataset(g.get(), "Acceleration", flatten3(p.acc, begin, n).data(), n, 3).get(), kAcceleration, u);
      }
      if (t == type_gas) {
        write_units(h5::write_dataset(g.get(), "InternalEnergy", p.internal_energy.data(), n, 1).get(), kInternalEnergy, u);
        write_units(h5::write_dataset(g.get(), "Density", p.density.data(), n, 1).get(), kDensity, u);
        write_units(h5::write_dataset(g.get(), "SmoothingLength", p.smoothing_length.data(), n, 1).get(), kSmoothingLength, u);
      }
      begin += n;
    }
    write_parameters_group(file.get(), snap, params);
    write_config_group(file.get());
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) throw InputError("cannot flush '" + path + "'");
  }
  out.commit();
}

namespace {

/// Per-type data read from one file, before the pieces are concatenated.
struct TypeData {
  std::vector<double> pos, vel, mass, pot, acc, u, rho, hsml;
  std::vector<uint64_t> id;
  bool has_pot = false, has_acc = false;
};

std::vector<std::string> snapshot_pieces(const std::string& path) {
  std::string first = path;
  if (!fs::exists(first)) {
    for (const std::string& c : {path + ".0.hdf5", path + ".hdf5"})
      if (fs::exists(c)) {
        first = c;
        break;
      }
  }
  h5::Handle f = h5::open_file(first);
  h5::Handle hdr = h5::open_group(f.get(), "Header", first);
  int64_t nfiles = 1;
  if (h5::attr_exists(hdr.get(), "NumFilesPerSnapshot"))
    nfiles = h5::read_attr_int(hdr.get(), "NumFilesPerSnapshot", "'" + first + "' /Header");
  if (nfiles < 1) throw InputError("'" + first + "': NumFilesPerSnapshot must be >= 1");
  if (nfiles == 1) return {first};
  static const std::regex piece(R"((.*)\.[0-9]+\.hdf5$)");
  std::smatch m;
  if (!std::regex_match(first, m, piece))
    throw InputError("'" + first + "': NumFilesPerSnapshot = " + std::to_string(nfiles) +
                     " but the name does not end in .N.hdf5, so the other pieces cannot be found");
  std::vector<std::string> out;
  for (int64_t k = 0; k < nfiles; ++k) {
    const std::string name = m[1].str() + "." + std::to_string(k) + ".hdf5";
    if (!fs::exists(name))
      throw InputError("'" + name + "': missing piece " + std::to_string(k) + " of " +
                       std::to_string(nfiles) + " of a multi-file snapshot");
    out.push_back(name);
  }
  return out;
}

double optional_attr(hid_t loc, const char* name, double fallback, const std::string& where) {
  return h5::attr_exists(loc, name) ? h5::read_attr_double(loc, name, where) : fallback;
}

void read_header(hid_t file, const std::string& path, SnapshotHeader& h) {
  const std::string where = "'" + path + "' /Header";
  h5::Handle hdr = h5::open_group(file, "Header", path);
  h.time = h5::read_attr_double(hdr.get(), "Time", where);
  h.redshift = optional_attr(hdr.get(), "Redshift", 0.0, where);
  h5::Handle params;
  if (h5::exists(file, "Parameters")) params = h5::open_group(file, "Parameters", path);
  if (h5::attr_exists(hdr.get(), "BoxSize")) {
    // SWIFT writes a 3-vector; an isolated run may write 0.
    h.box_size = h5::read_attr_doubles(hdr.get(), "BoxSize", where)[0];
  }
  // Cosmology: in Header (GADGET-2/3, AREPO, GIZMO, ours) or only in /Parameters (GADGET-4).
  for (hid_t loc : {hdr.get(), params ? params.get() : hid_t(-1)}) {
    if (loc < 0 || !h5::attr_exists(loc, "Omega0")) continue;
    const std::string w = loc == hdr.get() ? where : "'" + path + "' /Parameters";
    h.cosmology.omega0 = h5::read_attr_double(loc, "Omega0", w);
    h.cosmology.omega_lambda = optional_attr(loc, "OmegaLambda", 0.0, w);
    h.cosmology.omega_baryon = optional_attr(loc, "OmegaBaryon", 0.0, w);
    h.cosmology.hubble_param = optional_attr(loc, "HubbleParam", 1.0, w);
    h.has_cosmology = h.cosmology.omega0 > 0;
    break;
  }
  if (params && h5::attr_exists(params.get(), "ComovingIntegrationOn"))
    h.comoving = h5::read_attr_int(params.get(), "ComovingIntegrationOn", "'" + path + "' /Parameters") != 0;
  // Units: GADGET-4 and ours in /Parameters; GADGET-3/EAGLE in /Units; SWIFT in /Units with long names.
  struct Source {
    const char* group;
    const char* length;
    const char* mass;
    const char* velocity;
  };
  for (const Source& s : {Source{"Parameters", "UnitLength_in_cm", "UnitMass_in_g", "UnitVelocity_in_cm_per_s"},
                          Source{"Units", "UnitLength_in_cm", "UnitMass_in_g", "UnitVelocity_in_cm_per_s"}}) {
    if (!h5::exists(file, s.group)) continue;
    h5::Handle g = h5::open_group(file, s.group, path);
    if (!h5::attr_exists(g.get(), s.length)) continue;
    const std::string w = "'" + path + "' /" + s.group;
    h.units.length_cm = h5::read_attr_double(g.get(), s.length, w);
    h.units.mass_g = h5::read_attr_double(g.get(), s.mass, w);
    h.units.velocity_cm_per_s = h5::read_attr_double(g.get(), s.velocity, w);
    h.units_in_file = true;
    if (h5::attr_exists(g.get(), "GravityConstantInternal"))
      h.units.G = h5::read_attr_double(g.get(), "GravityConstantInternal", w);
    break;
  }
  // SWIFT: /Units with cgs values of the length, mass and time units.
  if (!h.units_in_file && h5::exists(file, "Units")) {
    h5::Handle g = h5::open_group(file, "Units", path);
    const char* L = "Unit length in cgs (U_L)";
    const char* M = "Unit mass in cgs (U_M)";
    const char* T = "Unit time in cgs (U_t)";
    if (h5::attr_exists(g.get(), L) && h5::attr_exists(g.get(), M) && h5::attr_exists(g.get(), T)) {
      const std::string w = "'" + path + "' /Units";
      h.units.length_cm = h5::read_attr_doubles(g.get(), L, w)[0];
      h.units.mass_g = h5::read_attr_doubles(g.get(), M, w)[0];
      h.units.velocity_cm_per_s = h.units.length_cm / h5::read_attr_doubles(g.get(), T, w)[0];
      h.units_in_file = true;
    }
  }
  h.G_in_file = h.units.G > 0;
  if (h.units.G <= 0) h.units.G = h.units.G_from_units();
}

void read_piece(const std::string& path, std::array<TypeData, num_types>& data,
                std::array<uint64_t, num_types>& total, SnapshotHeader& header, bool first) {
  h5::Handle f = h5::open_file(path);
  if (first) read_header(f.get(), path, header);
  const std::string where = "'" + path + "' /Header";
  h5::Handle hdr = h5::open_group(f.get(), "Header", path);
  const auto counts = h5::read_attr_u64s(hdr.get(), "NumPart_ThisFile", where);
  const auto masstable = h5::read_attr_doubles(hdr.get(), "MassTable", where);
  if (counts.size() > 7 || masstable.size() != counts.size())
    throw InputError(where + ": NumPart_ThisFile and MassTable should both have 6 entries (found " +
                     std::to_string(counts.size()) + " and " + std::to_string(masstable.size()) + ")");
  for (size_t t = 0; t < counts.size(); ++t) {
    const size_t n = counts[t];
    if (n == 0) continue;
    const std::string gname = "PartType" + std::to_string(t);
    if (t >= static_cast<size_t>(num_types))
      throw InputError(where + ": " + gname + " (" + std::to_string(n) + " particles) is not supported; protogal reads types 0-5");
    h5::Handle g = h5::open_group(f.get(), gname, path);
    const std::string w = "'" + path + "' /" + gname;
    TypeData& d = data[t];
    auto append = [](std::vector<double>& dst, const std::vector<double>& src) {
      dst.insert(dst.end(), src.begin(), src.end());
    };
    append(d.pos, h5::read_doubles(g.get(), "Coordinates", n, 3, w));
    append(d.vel, h5::read_doubles(g.get(), "Velocities", n, 3, w));
    const auto ids = h5::read_u64s(g.get(), "ParticleIDs", n, w);
    d.id.insert(d.id.end(), ids.begin(), ids.end());
    if (masstable[t] == 0) {
      if (!h5::exists(g.get(), "Masses"))
        throw InputError(w + ": missing dataset Masses (MassTable[" + std::to_string(t) + "] is 0)");
      append(d.mass, h5::read_doubles(g.get(), "Masses", n, 1, w));
    } else {
      d.mass.insert(d.mass.end(), n, masstable[t]);
    }
    // Optional fields are kept only if every piece has them.
    const bool pot = h5::exists(g.get(), "Potential");
    const bool acc = h5::exists(g.get(), "Acceleration");
    if (first || d.has_pot) d.has_pot = pot;
    if (first || d.has_acc) d.has_acc = acc;
    if (d.has_pot) append(d.pot, h5::read_doubles(g.get(), "Potential", n, 1, w));
    if (d.has_acc) append(d.acc, h5::read_doubles(g.get(), "Acceleration", n, 3, w));
    if (t == type_gas) {
      if (!h5::exists(g.get(), "InternalEnergy"))
        throw InputError(w + ": missing dataset InternalEnergy (required for gas particles)");
      append(d.u, h5::read_doubles(g.get(), "InternalEnergy", n, 1, w));
      append(d.rho, h5::exists(g.get(), "Density") ? h5::read_doubles(g.get(), "Density", n, 1, w)
                                                    : std::vector<double>(n, 0.0));
      append(d.hsml, h5::exists(g.get(), "SmoothingLength")
                         ? h5::read_doubles(g.get(), "SmoothingLength", n, 1, w)
                         : std::vector<double>(n, 0.0));
    }
    total[t] += n;
  }
}

}  // namespace

Snapshot read_snapshot(const std::string& path) {
  const auto pieces = snapshot_pieces(path);
  Snapshot snap;
  std::array<TypeData, num_types> data;
  std::array<uint64_t, num_types> total{};
  for (size_t k = 0; k < pieces.size(); ++k) read_piece(pieces[k], data, total, snap.header, k == 0);

  const size_t n = std::accumulate(total.begin(), total.end(), uint64_t(0));
  if (n == 0) throw InputError("'" + path + "': the snapshot holds no particles");
  ParticleStore& p = snap.particles;
  p.resize(n, total[type_gas]);
  size_t i = 0;
  for (int t = 0; t < num_types; ++t) {
    const TypeData& d = data[t];
    for (size_t k = 0; k < total[t]; ++k, ++i) {
      p.type[i] = static_cast<uint8_t>(t);
      p.id[i] = d.id[k];
      p.mass[i] = d.mass[k];
      p.pos[i] = Vec3(d.pos[3 * k], d.pos[3 * k + 1], d.pos[3 * k + 2]);
      p.vel[i] = Vec3(d.vel[3 * k], d.vel[3 * k + 1], d.vel[3 * k + 2]);
      if (d.has_pot) p.pot[i] = d.pot[k];
      if (d.has_acc) p.acc[i] = Vec3(d.acc[3 * k], d.acc[3 * k + 1], d.acc[3 * k + 2]);
      p.softening_class[i] = static_cast<uint8_t>(t);
      if (t == type_gas) {
        p.internal_energy[k] = d.u[k];
        p.density[k] = d.rho[k];
        p.smoothing_length[k] = d.hsml[k];
      }
    }
  }
  for (size_t k = 0; k < n; ++k) {
    if (!std::isfinite(p.mass[k]) || p.mass[k] < 0 || !p.pos[k].allFinite() || !p.vel[k].allFinite())
      throw InputError("'" + path + "': particle ID " + std::to_string(p.id[k]) +
                       " has a non-finite or negative mass, position or velocity");
  }
  std::vector<uint64_t> ids = p.id;
  std::sort(ids.begin(), ids.end());
  const auto dup = std::adjacent_find(ids.begin(), ids.end());
  if (dup != ids.end())
    throw InputError("'" + path + "': duplicate particle ID " + std::to_string(*dup) +
                     " (ParticleIDs must be unique across all types)");
  return snap;
}

}  // namespace protogal
