// The one read_snapshot: which reader a file needs, and what every reader shares (the
// assembly of per-type pieces, the checks); physical scales and the log line of a snapshot.
#include "snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <type_traits>
#include <utility>

#include "error.hpp"
#include "log.hpp"
#include "snapshot_detail.hpp"
#include "units.hpp"

namespace protogal {

namespace snapshot_detail {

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


/// Fills the store from per-type data (types in order, gas first), one array at a time:
/// each array of the store is made when its columns are copied in, and each column is
/// dropped as soon as it is, so the columns and the store are not held whole at once
/// (together they were 1.7 times the store, the peak of a tool that reads a snapshot).
/// The arrays that no file fills are made last.
void assemble(std::array<TypeData, num_types>&& data, const std::array<uint64_t, num_types>& total, Snapshot& snap) {
  const size_t n = std::accumulate(total.begin(), total.end(), uint64_t(0)), n_gas = total[type_gas];
  ParticleStore& p = snap.particles;
  p = ParticleStore{};
  auto release = [](auto& column) { std::decay_t<decltype(column)>().swap(column); };
  // copy(i, d, k, t) for store index i of row k of type t, type by type.
  auto each_row = [&](auto&& copy) {
    for (size_t t = 0, i = 0; t < size_t(num_types); ++t)
      for (size_t k = 0; k < total[t]; ++k, ++i) copy(i, data[t], k, t);
  };
  auto vec3 = [](const std::vector<double>& v, size_t k) { return Vec3(v[3 * k], v[3 * k + 1], v[3 * k + 2]); };
  p.type.resize(n);
  p.softening_class.resize(n);
  each_row([&](size_t i, TypeData&, size_t, size_t t) { p.type[i] = p.softening_class[i] = uint8_t(t); });
  p.id.resize(n);
  each_row([&](size_t i, TypeData& d, size_t k, size_t) { p.id[i] = d.id[k]; });
  for (TypeData& d : data) release(d.id);
  p.mass.resize(n);
  each_row([&](size_t i, TypeData& d, size_t k, size_t) { p.mass[i] = d.mass[k]; });
  for (TypeData& d : data) release(d.mass);
  p.pos.resize(n);
  each_row([&](size_t i, TypeData& d, size_t k, size_t) { p.pos[i] = vec3(d.pos, k); });
  for (TypeData& d : data) release(d.pos);
  p.vel.resize(n);
  each_row([&](size_t i, TypeData& d, size_t k, size_t) { p.vel[i] = vec3(d.vel, k); });
  for (TypeData& d : data) release(d.vel);
  p.pot.resize(n);
  each_row([&](size_t i, TypeData& d, size_t k, size_t) { p.pot[i] = d.has_pot ? d.pot[k] : 0.0; });
  for (TypeData& d : data) release(d.pot);
  p.acc.resize(n);
  each_row([&](size_t i, TypeData& d, size_t k, size_t) { p.acc[i] = d.has_acc ? vec3(d.acc, k) : Vec3::Zero(); });
  for (TypeData& d : data) release(d.acc);
  TypeData& gas = data[type_gas];
  for (auto [store, column] : {std::pair{&p.internal_energy, &gas.u}, std::pair{&p.density, &gas.rho},
                               std::pair{&p.smoothing_length, &gas.hsml}}) {
    column->resize(n_gas, 0.0);  // a file without the field: zero
    *store = std::move(*column);
  }
  if (gas.has_ne) snap.electron_abundance = std::move(gas.ne);
  p.resize(n, n_gas);  // the rest, which no file fills: steps unset, derivatives zero
}

}  // namespace snapshot_detail

namespace {

/// Periodic files: a position outside [0, BoxSize) (another code's rounding, an edited file)
/// is the same point wrapped into the box, which is what every tool then sees.
void wrap_into_box(const std::string& path, Snapshot& s) {
  const double L = s.header.box_size;
  if (!(L > 0)) return;
  size_t wrapped = 0;
  for (Vec3& x : s.particles.pos) {
    if ((x.array() >= 0).all() && (x.array() < L).all()) continue;
    ++wrapped;
    for (int d = 0; d < 3; ++d) {
      x[d] -= L * std::floor(x[d] / L);
      if (!(x[d] < L)) x[d] = 0;  // rounding of a tiny negative coordinate up to L
    }
  }
  if (wrapped > 0)
    log::info(log::format("'%s': %zu particles outside the periodic box of side %g wrapped into it", path.c_str(),
                          wrapped, L));
}

bool is_hdf5(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  return in.gcount() == 8 && std::memcmp(sig, "\x89HDF\r\n\x1a\n", 8) == 0;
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

namespace {

/// Keeps rows [begin, end) of each type of a whole snapshot.
void keep_rows(Snapshot& s, const snapshot_detail::TypeRows& rows) {
  ParticleStore& p = s.particles;
  std::vector<uint8_t> drop(p.size(), 1);
  std::array<uint64_t, num_types> seen{};
  for (size_t i = 0; i < p.size(); ++i) {
    const int t = p.type[i];
    drop[i] = !(seen[t] >= rows.begin[t] && seen[t] < rows.end[t]);
    ++seen[t];
  }
  if (!s.electron_abundance.empty()) {
    std::vector<double> ne;
    for (size_t i = 0; i < s.electron_abundance.size(); ++i)
      if (!drop[i]) ne.push_back(s.electron_abundance[i]);
    s.electron_abundance = std::move(ne);
  }
  p.remove_marked(drop);
}

bool is_gadget_binary(const std::string& path) {
  namespace fs = std::filesystem;
  const bool exists = fs::exists(path);
  return (exists && !is_hdf5(path)) || (!exists && fs::exists(path + ".0") && !is_hdf5(path + ".0"));
}

}  // namespace

Snapshot read_snapshot(const std::string& path) {
  Snapshot s = is_gadget_binary(path) ? snapshot_detail::read_gadget_binary(path)
                                      : snapshot_detail::read_hdf5_snapshot(path);
  wrap_into_box(path, s);
  return s;
}

void SnapshotShare::index_types() {
  const auto mine = snap.particles.counts();
  uint64_t before = 0, local_start = 0;
  for (int t = 0; t < num_types; ++t) {
    shift[t] = before + first[t] - local_start;  // unsigned wrap-around cancels in i + shift
    before += total[t];
    local_start += mine[t];
  }
}

SnapshotShare SnapshotShare::whole(Snapshot snap) {
  SnapshotShare s;
  s.total = snap.particles.counts();
  s.snap = std::move(snap);
  s.index_types();
  return s;
}

SnapshotShare read_snapshot_share(const std::string& path, int part, int parts) {
  if (parts == 1) return SnapshotShare::whole(read_snapshot(path));
  SnapshotShare share;
  snapshot_detail::TypeRows rows;
  const bool binary = is_gadget_binary(path);
  Snapshot whole;
  if (binary) {
    whole = read_snapshot(path);
    share.total = whole.particles.counts();
  } else {
    share.total = snapshot_detail::hdf5_type_totals(path);
  }
  for (int t = 0; t < num_types; ++t) {
    rows.begin[t] = share.total[t] * uint64_t(part) / uint64_t(parts);
    rows.end[t] = share.total[t] * uint64_t(part + 1) / uint64_t(parts);
    share.first[t] = rows.begin[t];
  }
  if (std::accumulate(share.total.begin(), share.total.end(), uint64_t(0)) == 0)
    throw InputError("'" + path + "': the snapshot holds no particles");
  if (binary) {
    share.snap = std::move(whole);
    keep_rows(share.snap, rows);
  } else {
    share.snap = snapshot_detail::read_hdf5_snapshot(path, &rows);
    wrap_into_box(path, share.snap);
  }
  share.index_types();
  return share;
}

}  // namespace protogal
