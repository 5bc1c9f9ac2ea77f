#include "snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <fstream>
#include <cstring>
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
  std::vector<double> pos, vel, mass, pot, acc, u, rho, hsml, ne;
  std::vector<uint64_t> id;
  bool has_pot = false, has_acc = false, has_ne = false;
};

/// The first of `names` that `g` holds ("" if none): GADGET's singular names, SWIFT's plural ones.
std::string dataset_name(hid_t g, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (h5::exists(g, n)) return n;
  return "";
}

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
  h.format = "GADGET-HDF5";
  if (h5::attr_exists(hdr.get(), "Code") && h5::read_attr_string(hdr.get(), "Code", where) == "SWIFT") h.format = "SWIFT";
  if (h.format == "SWIFT" && h5::exists(file, "Cosmology")) {
    // SWIFT: h-free cosmology in /Cosmology; Header Time is cosmic time, Scale-factor is a.
    h5::Handle c = h5::open_group(file, "Cosmology", path);
    const std::string w = "'" + path + "' /Cosmology";
    if (h5::attr_exists(c.get(), "Cosmological run") && h5::read_attr_doubles(c.get(), "Cosmological run", w)[0] != 0) {
      h.cosmology.omega0 = h5::read_attr_doubles(c.get(), "Omega_m", w)[0];
      h.cosmology.omega_lambda = h5::read_attr_doubles(c.get(), "Omega_lambda", w)[0];
      h.cosmology.omega_baryon = h5::read_attr_doubles(c.get(), "Omega_b", w)[0];
      h.cosmology.hubble_param = h5::read_attr_doubles(c.get(), "h", w)[0];
      h.has_cosmology = h.comoving = true;
      h.redshift = h5::read_attr_doubles(c.get(), "Redshift", w)[0];
      h.time = 1 / (1 + h.redshift);
    }
  }
  h5::Handle params;
  if (h5::exists(file, "Parameters")) params = h5::open_group(file, "Parameters", path);
  if (h5::attr_exists(hdr.get(), "BoxSize")) {
    // SWIFT writes a 3-vector; an isolated run may write 0.
    h.box_size = h5::read_attr_doubles(hdr.get(), "BoxSize", where)[0];
  }
  // Cosmology: in Header (GADGET-2/3, AREPO, GIZMO, ours) or only in /Parameters (GADGET-4).
  for (hid_t loc : {hdr.get(), params ? params.get() : hid_t(-1)}) {
    if (h.format == "SWIFT" || loc < 0 || !h5::attr_exists(loc, "Omega0")) continue;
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
    h.units_source = "'" + path + "' /" + s.group;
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
      h.units_source = "'" + path + "' /Units (SWIFT)";
    }
  }
  if (!h.units_in_file) h.units_source = "GADGET defaults (kpc/h, 1e10 Msun/h, km/s): the file declares no units";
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
      const std::string u = dataset_name(g.get(), {"InternalEnergy", "InternalEnergies"});
      if (u.empty()) throw InputError(w + ": missing dataset InternalEnergy (required for gas particles)");
      append(d.u, h5::read_doubles(g.get(), u, n, 1, w));
      const std::string rho = dataset_name(g.get(), {"Density", "Densities"});
      const std::string hs = dataset_name(g.get(), {"SmoothingLength", "SmoothingLengths"});
      append(d.rho, rho.empty() ? std::vector<double>(n, 0.0) : h5::read_doubles(g.get(), rho, n, 1, w));
      append(d.hsml, hs.empty() ? std::vector<double>(n, 0.0) : h5::read_doubles(g.get(), hs, n, 1, w));
      const bool ne = h5::exists(g.get(), "ElectronAbundance");
      if (first || d.has_ne) d.has_ne = ne;
      if (d.has_ne) append(d.ne, h5::read_doubles(g.get(), "ElectronAbundance", n, 1, w));
    }
    total[t] += n;
  }
}

}  // namespace

namespace {

/// Validation shared by every format: finite masses, positions and velocities; unique IDs.
void check_particles(const std::string& path, const ParticleStore& p) {
  for (size_t k = 0; k < p.size(); ++k) {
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
}

/// Fills the store from per-type data (types in order, gas first).
void assemble(const std::array<TypeData, num_types>& data, const std::array<uint64_t, num_types>& total,
              Snapshot& snap) {
  const size_t n = std::accumulate(total.begin(), total.end(), uint64_t(0));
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
        p.density[k] = d.rho.empty() ? 0.0 : d.rho[k];
        p.smoothing_length[k] = d.hsml.empty() ? 0.0 : d.hsml[k];
      }
    }
  }
  if (data[type_gas].has_ne) snap.electron_abundance = data[type_gas].ne;
}

/// SWIFT writes h-free comoving lengths and masses and peculiar velocities a dx/dt, with
/// smoothing lengths of kernel support 1.825742 h (cubic spline): turn them into GADGET's
/// h-scaled numbers, v_pec / sqrt(a), and our h (support 2h).
void swift_to_gadget(Snapshot& snap) {
  SnapshotHeader& hd = snap.header;
  ParticleStore& p = snap.particles;
  const double h = hd.has_cosmology ? hd.cosmology.hubble_param : 1.0;
  const double a = hd.has_cosmology ? 1 / (1 + hd.redshift) : 1.0;
  const double vfac = hd.has_cosmology ? 1 / std::sqrt(a) : 1.0;
  for (size_t i = 0; i < p.size(); ++i) {
    p.pos[i] *= h;
    p.mass[i] *= h;
    p.vel[i] *= vfac;
  }
  for (size_t i = 0; i < p.count(type_gas); ++i) {
    p.density[i] /= h * h;
    p.smoothing_length[i] *= h * 1.825742 / 2;
  }
  hd.box_size *= h;
}

bool is_hdf5(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  return in.gcount() == 8 && std::memcmp(sig, "\x89HDF\r\n\x1a\n", 8) == 0;
}

/// Fortran-record reader for legacy GADGET binary snapshots, either byte order.
class BinaryFile {
 public:
  explicit BinaryFile(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw InputError("'" + path + "': cannot open");
    const uint32_t first = raw32();
    const uint32_t swapped = bswap(first);
    if (first == 256 || first == 8) swap_ = false;
    else if (swapped == 256 || swapped == 8) swap_ = true;
    else throw InputError("'" + path + "': not an HDF5 file, nor a GADGET binary snapshot (first record length " +
                          std::to_string(first) + ", expected 256 or 8)");
    format2_ = (swap_ ? swapped : first) == 8;
    in_.seekg(0);
  }
  bool format2() const { return format2_; }
  bool swapped() const { return swap_; }
  /// The next block: its format-2 label (empty in format 1) and its bytes; false at the end.
  bool next(std::string& label, std::vector<char>& bytes) {
    label.clear();
    if (in_.peek() == EOF) return false;
    if (format2_) {
      std::vector<char> tag;
      record(tag);
      if (tag.size() != 8) throw InputError("'" + path_ + "': a format-2 block label record is not 8 bytes");
      label.assign(tag.data(), 4);
      while (!label.empty() && label.back() == ' ') label.pop_back();
      if (in_.peek() == EOF) throw InputError("'" + path_ + "': truncated after block label " + label);
    }
    record(bytes);
    return true;
  }
  uint32_t u32(const char* p) const { return fix(*reinterpret_cast<const uint32_t*>(p)); }
  double f64(const char* p) const {
    uint64_t v;
    std::memcpy(&v, p, 8);
    if (swap_) v = __builtin_bswap64(v);
    double d;
    std::memcpy(&d, &v, 8);
    return d;
  }
  float f32(const char* p) const {
    uint32_t v = u32(p);
    float f;
    std::memcpy(&f, &v, 4);
    return f;
  }
  uint64_t u64(const char* p) const {
    uint64_t v;
    std::memcpy(&v, p, 8);
    return swap_ ? __builtin_bswap64(v) : v;
  }
  const std::string& path() const { return path_; }

 private:
  static uint32_t bswap(uint32_t v) { return __builtin_bswap32(v); }
  uint32_t fix(uint32_t v) const { return swap_ ? bswap(v) : v; }
  uint32_t raw32() {
    uint32_t v = 0;
    in_.read(reinterpret_cast<char*>(&v), 4);
    if (in_.gcount() != 4) throw InputError("'" + path_ + "': truncated (a record marker is cut off)");
    return v;
  }
  void record(std::vector<char>& bytes) {
    const uint32_t len = fix(raw32());
    bytes.resize(len);
    in_.read(bytes.data(), len);
    if (uint32_t(in_.gcount()) != len) throw InputError("'" + path_ + "': truncated inside a record of " + std::to_string(len) + " bytes");
    if (fix(raw32()) != len) throw InputError("'" + path_ + "': record markers disagree (damaged file)");
  }
  std::string path_;
  std::ifstream in_;
  bool swap_ = false, format2_ = false;
};

/// Values of a block as doubles, float32 or float64 by its length.
std::vector<double> block_reals(const BinaryFile& f, const std::vector<char>& b, size_t count, const std::string& what) {
  std::vector<double> out(count);
  if (count == 0) return out;
  if (b.size() == 4 * count) {
    for (size_t i = 0; i < count; ++i) out[i] = f.f32(b.data() + 4 * i);
  } else if (b.size() == 8 * count) {
    for (size_t i = 0; i < count; ++i) out[i] = f.f64(b.data() + 8 * i);
  } else {
    throw InputError("'" + f.path() + "': block " + what + " holds " + std::to_string(b.size()) + " bytes, expected " +
                     std::to_string(count) + " float32 or float64 values");
  }
  return out;
}

void read_binary_piece(const std::string& path, std::array<TypeData, num_types>& data,
                       std::array<uint64_t, num_types>& total, SnapshotHeader& hd, int& num_files, bool first) {
  BinaryFile f(path);
  std::string label;
  std::vector<char> b;
  if (!f.next(label, b) || b.size() != 256)
    throw InputError("'" + path + "': the header record must be 256 bytes");
  std::array<uint64_t, num_types> n{};
  double masstable[num_types];
  for (int t = 0; t < num_types; ++t) {
    n[t] = f.u32(b.data() + 4 * t);
    masstable[t] = f.f64(b.data() + 24 + 8 * t);
  }
  if (first) {
    hd.time = f.f64(b.data() + 72);
    hd.redshift = f.f64(b.data() + 80);
    num_files = int(f.u32(b.data() + 124));
    hd.box_size = f.f64(b.data() + 128);
    hd.cosmology.omega0 = f.f64(b.data() + 136);
    hd.cosmology.omega_lambda = f.f64(b.data() + 144);
    hd.cosmology.hubble_param = f.f64(b.data() + 152);
    hd.has_cosmology = hd.cosmology.omega0 > 0 && hd.cosmology.hubble_param > 0;
    hd.comoving = hd.has_cosmology && hd.redshift > 0;
    hd.format = std::string("GADGET binary, SnapFormat ") + (f.format2() ? "2" : "1") +
                (f.swapped() ? ", byte-swapped" : ", native byte order");
    hd.units_source = "GADGET defaults (kpc/h, 1e10 Msun/h, km/s): binary snapshots carry no units";
    hd.units.G = hd.units.G_from_units();
  }
  const uint64_t nall = std::accumulate(n.begin(), n.end(), uint64_t(0));
  uint64_t nmass = 0;
  for (int t = 0; t < num_types; ++t)
    if (masstable[t] == 0) nmass += n[t];
  // Format 1 has a fixed order; format 2 names its blocks.
  static const char* order[] = {"POS", "VEL", "ID", "MASS", "U", "RHO", "HSML"};
  std::map<std::string, std::vector<char>> blocks;
  for (int k = 0; f.next(label, b); ++k) {
    if (!f.format2()) {
      if (k == 3 && nmass == 0) ++k;  // no MASS block when every type has a MassTable entry
      if (k >= 7) break;
      label = order[k];
    }
    blocks[label] = b;
  }
  for (const char* need : {"POS", "VEL", "ID"})
    if (!blocks.count(need)) throw InputError("'" + path + "': missing block " + std::string(need));
  const auto pos = block_reals(f, blocks["POS"], 3 * nall, "POS");
  const auto vel = block_reals(f, blocks["VEL"], 3 * nall, "VEL");
  const auto& idb = blocks["ID"];
  const bool long_ids = idb.size() == 8 * nall;
  if (!long_ids && idb.size() != 4 * nall)
    throw InputError("'" + path + "': block ID holds " + std::to_string(idb.size()) + " bytes for " +
                     std::to_string(nall) + " particles");
  std::vector<double> mass;
  if (nmass > 0) {
    if (!blocks.count("MASS")) throw InputError("'" + path + "': missing block MASS (a MassTable entry is 0)");
    mass = block_reals(f, blocks["MASS"], nmass, "MASS");
  }
  const uint64_t ng = n[type_gas];
  std::vector<double> u, rho, hsml;
  if (ng > 0) {
    if (!blocks.count("U")) throw InputError("'" + path + "': missing block U (required for gas particles)");
    u = block_reals(f, blocks["U"], ng, "U");
    if (blocks.count("RHO")) rho = block_reals(f, blocks["RHO"], ng, "RHO");
    if (blocks.count("HSML")) hsml = block_reals(f, blocks["HSML"], ng, "HSML");
  }
  size_t off = 0, moff = 0;
  for (int t = 0; t < num_types; ++t) {
    TypeData& d = data[t];
    for (uint64_t k = 0; k < n[t]; ++k, ++off) {
      for (int c = 0; c < 3; ++c) {
        d.pos.push_back(pos[3 * off + c]);
        d.vel.push_back(vel[3 * off + c]);
      }
      d.id.push_back(long_ids ? f.u64(idb.data() + 8 * off) : f.u32(idb.data() + 4 * off));
      d.mass.push_back(masstable[t] == 0 ? mass[moff++] : masstable[t]);
      if (t == type_gas) {
        d.u.push_back(u[k]);
        d.rho.push_back(rho.empty() ? 0.0 : rho[k]);
        d.hsml.push_back(hsml.empty() ? 0.0 : hsml[k]);
      }
    }
    total[t] += n[t];
  }
}

Snapshot read_gadget_binary(const std::string& path) {
  // Single file, or pieces NAME.0, NAME.1, ... (pass NAME.0 or NAME).
  std::string first = path;
  if (!fs::exists(first) && fs::exists(path + ".0")) first = path + ".0";
  Snapshot snap;
  std::array<TypeData, num_types> data;
  std::array<uint64_t, num_types> total{};
  int num_files = 1;
  read_binary_piece(first, data, total, snap.header, num_files, true);
  if (num_files > 1) {
    static const std::regex piece(R"((.*)\.0$)");
    std::smatch m;
    if (!std::regex_match(first, m, piece))
      throw InputError("'" + first + "': the header says " + std::to_string(num_files) +
                       " files but the name does not end in .0, so the other pieces cannot be found");
    for (int k = 1; k < num_files; ++k) {
      const std::string name = m[1].str() + "." + std::to_string(k);
      if (!fs::exists(name)) throw InputError("'" + name + "': missing piece " + std::to_string(k) + " of a multi-file snapshot");
      read_binary_piece(name, data, total, snap.header, num_files, false);
    }
  }
  if (std::accumulate(total.begin(), total.end(), uint64_t(0)) == 0)
    throw InputError("'" + path + "': the snapshot holds no particles");
  assemble(data, total, snap);
  check_particles(path, snap.particles);
  return snap;
}

}  // namespace

PhysicalScale physical_scale(const SnapshotHeader& hd) {
  PhysicalScale s;
  s.a = hd.has_cosmology && hd.redshift > 0 ? 1 / (1 + hd.redshift) : 1.0;
  s.h = hd.has_cosmology ? hd.cosmology.hubble_param : 1.0;
  s.kpc = hd.units.length_cm / constants::kpc_cm * s.a / s.h;
  s.msun = hd.units.mass_g / constants::solar_mass_g / s.h;
  return s;
}

std::string describe_snapshot(const std::string& path, const Snapshot& snap) {
  const SnapshotHeader& h = snap.header;
  return log::format("%s: %s, %zu particles, %s, units from %s", path.c_str(), h.format.c_str(), snap.particles.size(),
                     h.has_cosmology ? log::format("z = %g (Omega0 %g, OmegaLambda %g, h %g)", h.redshift,
                                                   h.cosmology.omega0, h.cosmology.omega_lambda, h.cosmology.hubble_param)
                                           .c_str()
                                     : log::format("time %g", h.time).c_str(),
                     h.units_source.c_str());
}

Snapshot read_snapshot(const std::string& path) {
  const bool exists = fs::exists(path);
  if ((exists && !is_hdf5(path)) || (!exists && fs::exists(path + ".0") && !is_hdf5(path + ".0")))
    return read_gadget_binary(path);
  const auto pieces = snapshot_pieces(path);
  Snapshot snap;
  std::array<TypeData, num_types> data;
  std::array<uint64_t, num_types> total{};
  for (size_t k = 0; k < pieces.size(); ++k) read_piece(pieces[k], data, total, snap.header, k == 0);
  if (std::accumulate(total.begin(), total.end(), uint64_t(0)) == 0)
    throw InputError("'" + path + "': the snapshot holds no particles");
  assemble(data, total, snap);
  if (snap.header.format == "SWIFT") swift_to_gadget(snap);
  check_particles(path, snap.particles);
  return snap;
}

}  // namespace protogal
