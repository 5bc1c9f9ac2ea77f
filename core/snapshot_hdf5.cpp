// Reads HDF5 snapshots as GADGET-2/3/4 and SWIFT write them (and ours), single or
// multi-file, and returns them in GADGET's conventions (SWIFT's converted).
#include <cmath>
#include <filesystem>
#include <numeric>
#include <regex>

#include "error.hpp"
#include "hdf5_util.hpp"
#include "log.hpp"
#include "snapshot_detail.hpp"

namespace protogal::snapshot_detail {

namespace {

namespace fs = std::filesystem;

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

/// Reads one piece; with `rows`, only the rows of each type inside rows->begin/end (counted
/// over all pieces, `seen` being the rows of the pieces before this one).
void read_piece(const std::string& path, std::array<TypeData, num_types>& data,
                std::array<uint64_t, num_types>& total, SnapshotHeader& header, bool first, const TypeRows* rows,
                std::array<uint64_t, num_types>& seen) {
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
    // The rows of this piece to keep: [r0, r0 + m).
    size_t r0 = 0, m = n;
    if (rows) {
      const uint64_t a = std::max<uint64_t>(rows->begin[t], seen[t]), b = std::min<uint64_t>(rows->end[t], seen[t] + n);
      r0 = size_t(a - seen[t]);
      m = b > a ? size_t(b - a) : 0;
      seen[t] += n;
      if (m == 0) continue;
    }
    h5::Handle g = h5::open_group(f.get(), gname, path);
    const std::string w = "'" + path + "' /" + gname;
    TypeData& d = data[t];
    const bool first_of_type = d.id.empty();  // optional fields are kept only if every piece read has them
    auto append = [](std::vector<double>& dst, const std::vector<double>& src) {
      dst.insert(dst.end(), src.begin(), src.end());
    };
    auto read = [&](const std::string& name, size_t ncol) { return h5::read_doubles(g.get(), name, n, ncol, r0, m, w); };
    append(d.pos, read("Coordinates", 3));
    append(d.vel, read("Velocities", 3));
    const auto ids = h5::read_u64s(g.get(), "ParticleIDs", n, r0, m, w);
    d.id.insert(d.id.end(), ids.begin(), ids.end());
    if (masstable[t] == 0) {
      if (!h5::exists(g.get(), "Masses"))
        throw InputError(w + ": missing dataset Masses (MassTable[" + std::to_string(t) + "] is 0)");
      append(d.mass, read("Masses", 1));
    } else {
      d.mass.insert(d.mass.end(), m, masstable[t]);
    }
    const bool pot = h5::exists(g.get(), "Potential");
    const bool acc = h5::exists(g.get(), "Acceleration");
    if (first_of_type || d.has_pot) d.has_pot = pot;
    if (first_of_type || d.has_acc) d.has_acc = acc;
    if (d.has_pot) append(d.pot, read("Potential", 1));
    if (d.has_acc) append(d.acc, read("Acceleration", 3));
    if (t == type_gas) {
      const std::string u = dataset_name(g.get(), {"InternalEnergy", "InternalEnergies"});
      if (u.empty()) throw InputError(w + ": missing dataset InternalEnergy (required for gas particles)");
      append(d.u, read(u, 1));
      const std::string rho = dataset_name(g.get(), {"Density", "Densities"});
      const std::string hs = dataset_name(g.get(), {"SmoothingLength", "SmoothingLengths"});
      append(d.rho, rho.empty() ? std::vector<double>(m, 0.0) : read(rho, 1));
      append(d.hsml, hs.empty() ? std::vector<double>(m, 0.0) : read(hs, 1));
      const bool ne = h5::exists(g.get(), "ElectronAbundance");
      if (first_of_type || d.has_ne) d.has_ne = ne;
      if (d.has_ne) append(d.ne, read("ElectronAbundance", 1));
    }
    total[t] += m;
  }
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

}  // namespace

std::array<uint64_t, num_types> hdf5_type_totals(const std::string& path) {
  std::array<uint64_t, num_types> total{};
  for (const std::string& piece : snapshot_pieces(path)) {
    h5::Handle f = h5::open_file(piece);
    h5::Handle hdr = h5::open_group(f.get(), "Header", piece);
    const auto counts = h5::read_attr_u64s(hdr.get(), "NumPart_ThisFile", "'" + piece + "' /Header");
    for (size_t t = 0; t < counts.size() && t < size_t(num_types); ++t) total[t] += counts[t];
  }
  return total;
}

Snapshot read_hdf5_snapshot(const std::string& path, const TypeRows* rows) {
  const auto pieces = snapshot_pieces(path);
  Snapshot snap;
  std::array<TypeData, num_types> data;
  std::array<uint64_t, num_types> total{}, seen{};
  for (size_t k = 0; k < pieces.size(); ++k) read_piece(pieces[k], data, total, snap.header, k == 0, rows, seen);
  if (!rows && std::accumulate(total.begin(), total.end(), uint64_t(0)) == 0)
    throw InputError("'" + path + "': the snapshot holds no particles");
  assemble(std::move(data), total, snap);
  if (snap.header.format == "SWIFT") swift_to_gadget(snap);
  check_particles(path, snap.particles);
  return snap;
}

}  // namespace protogal::snapshot_detail

namespace protogal {

SnapshotHeader read_hdf5_header(const std::string& path) {
  h5::Handle f = h5::open_file(path);
  SnapshotHeader h;
  snapshot_detail::read_header(f.get(), path, h);
  return h;
}

}  // namespace protogal
