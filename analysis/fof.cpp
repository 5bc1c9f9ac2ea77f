#include "fof.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>

#include <sstream>

#include "error.hpp"
#include "log.hpp"
#include "octree.hpp"
#include "periodic.hpp"

namespace protogal {

namespace {

/// Concurrent union-find: a root only ever points to a smaller index, so each
/// component's root is its smallest member whatever the order of the unions.
class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n) {
    for (size_t i = 0; i < n; ++i) parent_[i].store(uint32_t(i), std::memory_order_relaxed);
  }
  uint32_t find(uint32_t x) {
    while (true) {
      uint32_t p = parent_[x].load(std::memory_order_relaxed);
      if (p == x) return x;
      const uint32_t gp = parent_[p].load(std::memory_order_relaxed);
      if (gp != p) parent_[x].compare_exchange_weak(p, gp, std::memory_order_relaxed);  // path halving
      x = gp;
    }
  }
  void unite(uint32_t a, uint32_t b) {
    while (true) {
      a = find(a);
      b = find(b);
      if (a == b) return;
      if (a < b) std::swap(a, b);
      uint32_t expected = a;
      if (parent_[a].compare_exchange_strong(expected, b, std::memory_order_relaxed)) return;
    }
  }

 private:
  std::vector<std::atomic<uint32_t>> parent_;
};

/// An octree whose every particle is an "SPH" particle of support l: its ball queries then
/// return the neighbours within l, adaptively in clustered regions.
struct LinkTree {
  Octree tree;
  LinkTree(const std::vector<Vec3>& pos, double l, double box) {
    const std::vector<double> mass(pos.size(), 1.0), support(pos.size(), 0.0);
    tree.build(pos, mass, support, 16);
    tree.set_sph_support(std::vector<double>(pos.size(), l), pos.size());
    tree.set_period(box);
  }
  /// f(j, r2) for every point within l of x (through the faces of a periodic box).
  template <class F>
  void neighbours(const Vec3& x, double l, F&& f) const {
    const auto& order = tree.order();
    const double c[3] = {x[0], x[1], x[2]};
    tree.for_each_sph_in_ball(c, l, [&](uint32_t k, double r2, const double*) { f(order[k], r2); });
  }
};

std::vector<Vec3> wrapped(const std::vector<Vec3>& pos, double box) {
  std::vector<Vec3> w(pos);
  for (auto& x : w)
    for (int d = 0; d < 3; ++d) x[d] = into_box(x[d], box);
  return w;
}

/// Secondaries (types not linked themselves) join the group of their nearest linked
/// particle within l, if any.
void attach_secondaries(const ParticleStore& p, const FofOptions& opt, const std::vector<Vec3>& pos,
                        const std::vector<uint32_t>& root, double l, double box, std::vector<int64_t>& group_of) {
  bool any_secondary = false;
  for (int t = 0; t < num_types; ++t) any_secondary |= opt.secondary[t] && !opt.primary[t];
  if (!any_secondary) return;
  const std::vector<Vec3> wpos = wrapped(pos, box);
  const LinkTree lt(wpos, l, box);
  std::vector<uint32_t> sec;
  for (size_t i = 0; i < p.size(); ++i)
    if (opt.secondary[p.type[i]] && !opt.primary[p.type[i]]) sec.push_back(uint32_t(i));
#pragma omp parallel for schedule(dynamic, 256)
  for (size_t s = 0; s < sec.size(); ++s) {
    Vec3 x = p.pos[sec[s]];
    for (int d = 0; d < 3; ++d) x[d] = into_box(x[d], box);
    double best = HUGE_VAL;
    int64_t best_k = -1;
    lt.neighbours(x, l, [&](uint32_t k, double r2) {
      if (r2 < best || (r2 == best && int64_t(k) < best_k)) {
        best = r2;
        best_k = k;
      }
    });
    if (best_k >= 0) group_of[sec[s]] = int64_t(root[best_k]);
  }
}

/// The groups of `group_of` (store index -> provisional group slot) with at least
/// `min_length` members, measured (centre of mass by the minimum image in a periodic box)
/// and sorted by decreasing length, then mass, then smallest member ID.
std::vector<FofGroup> measure_groups(const ParticleStore& p, const std::vector<int64_t>& group_of, size_t slots,
                                     size_t min_length, double box) {
  std::vector<std::vector<uint32_t>> members(slots);
  for (size_t i = 0; i < p.size(); ++i)
    if (group_of[i] >= 0) members[size_t(group_of[i])].push_back(uint32_t(i));
  std::vector<FofGroup> groups;
  for (auto& m : members) {
    if (m.size() < min_length || m.empty()) continue;
    FofGroup g;
    g.members = std::move(m);
    const Vec3 ref = p.pos[g.members.front()];
    for (uint32_t i : g.members) {
      Vec3 d = p.pos[i] - ref;
      for (int k = 0; k < 3; ++k) d[k] = nearest_image(d[k], box);
      g.len++;
      g.mass += p.mass[i];
      g.pos += p.mass[i] * d;
      g.vel += p.mass[i] * p.vel[i];
      g.len_type[p.type[i]]++;
      g.mass_type[p.type[i]] += p.mass[i];
    }
    g.pos = ref + g.pos / g.mass;
    for (int k = 0; k < 3; ++k) g.pos[k] = into_box(g.pos[k], box);
    g.vel /= g.mass;
    groups.push_back(std::move(g));
  }
  std::sort(groups.begin(), groups.end(), [&](const FofGroup& a, const FofGroup& b) {
    if (a.len != b.len) return a.len > b.len;
    if (a.mass != b.mass) return a.mass > b.mass;
    return p.id[a.members.front()] < p.id[b.members.front()];
  });
  return groups;
}

std::array<bool, num_types> parse_types(const std::string& s, const char* key) {
  std::array<bool, num_types> out{};
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    if (item.size() != 1 || item[0] < '0' || item[0] > '5')
      throw InputError(std::string("FoF:") + key + ": expected particle types 0-5 separated by commas, got '" + s + "'");
    out[item[0] - '0'] = true;
  }
  return out;
}

}  // namespace

void FofOptions::declare(Parameters& p) {
  p.declare({.section = "FoF", .key = "primary_types", .type = ParamType::string, .default_value = "auto",
             .doc = "particle types linked, comma-separated, or auto: 1 (dark matter, GADGET's default) when the "
                    "snapshot has it, else 0 (gas); the paper links gas, 0"});
  p.declare({.section = "FoF", .key = "secondary_types", .type = ParamType::string, .default_value = "",
             .doc = "types attached to their nearest linked particle within the linking length"});
  p.declare({.section = "FoF", .key = "linking_length", .type = ParamType::real, .default_value = "0",
             .unit = "internal length (comoving)", .doc = "absolute linking length (0: FoF:b times the mean separation)",
             .min = 0.0});
  p.declare({.section = "FoF", .key = "b", .type = ParamType::real, .default_value = "0.2",
             .doc = "linking length in units of the primaries' mean interparticle separation (from the cosmic "
                    "mean density, or the periodic box)", .min = 1e-6, .max = 1.0});
  p.declare({.section = "FoF", .key = "overdensity", .type = ParamType::real, .default_value = "0",
             .doc = "link only gas with SPH density above this times the cosmic mean gas density (the paper: 1000)",
             .min = 0.0});
  p.declare({.section = "FoF", .key = "density_min", .type = ParamType::real, .default_value = "0",
             .unit = "internal density (comoving)", .doc = "link only gas with SPH density above this", .min = 0.0});
  p.declare({.section = "FoF", .key = "min_length", .type = ParamType::integer, .default_value = "32",
             .doc = "smallest group kept (GADGET's FOF_GROUP_MIN_LEN)", .min = 1.0});
}

FofOptions FofOptions::from(const Parameters& p) {
  FofOptions opt;
  const std::string primary = p.string("FoF", "primary_types");
  opt.primary_auto = primary == "auto";
  if (!opt.primary_auto) {
    opt.primary = parse_types(primary, "primary_types");
    if (std::count(opt.primary.begin(), opt.primary.end(), true) == 0)
      throw InputError("FoF:primary_types names no particle type");
  }
  opt.secondary = parse_types(p.string("FoF", "secondary_types"), "secondary_types");
  opt.linking_length = p.real("FoF", "linking_length");
  opt.b = p.real("FoF", "b");
  opt.overdensity = p.real("FoF", "overdensity");
  opt.density_min = p.real("FoF", "density_min");
  opt.min_length = size_t(p.integer("FoF", "min_length"));
  return opt;
}

FofOptions FofOptions::for_snapshot(const ParticleStore& p) const {
  if (!primary_auto) return *this;
  FofOptions o = *this;
  o.primary = {};
  o.primary[p.count(type_dm) > 0 ? type_dm : type_gas] = true;
  return o;
}

std::vector<uint32_t> fof_roots(const std::vector<Vec3>& pos_in, double l, double box) {
  const size_t n = pos_in.size();
  if (n == 0) return {};
  if (!(l > 0)) throw InputError("friends-of-friends: the linking length must be > 0");
  if (box > 0 && l >= 0.5 * box) throw InputError("friends-of-friends: the linking length must be below half the box");
  const std::vector<Vec3> pos = wrapped(pos_in, box);
  const LinkTree lt(pos, l, box);
  UnionFind uf(n);
#pragma omp parallel for schedule(dynamic, 256)
  for (size_t i = 0; i < n; ++i)
    lt.neighbours(pos[i], l, [&](uint32_t j, double) {
      if (j > i) uf.unite(uint32_t(i), j);  // each pair is found from both ends; one is enough
    });
  std::vector<uint32_t> root(n);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) root[i] = uf.find(uint32_t(i));
  return root;
}

FofCatalogue find_groups(const Snapshot& snap, const FofOptions& opt) {
  const ParticleStore& p = snap.particles;
  const SnapshotHeader& h = snap.header;
  const size_t ng = p.count(type_gas);
  const bool density_cut = opt.overdensity > 0 || opt.density_min > 0;
  FofCatalogue cat;
  for (int t = 0; t < num_types; ++t)
    if (opt.primary[t] && t != type_gas && density_cut)
      throw InputError("FoF: the density selection uses the gas's SPH Density; link gas alone (FoF:primary_types 0) "
                       "or drop FoF:overdensity and FoF:density_min");
  // The cosmic mean density of the linked species (comoving, internal units), when known.
  double species_density = 0;
  if (h.has_cosmology && h.cosmology.omega0 > 0) {
    UnitSystem u = h.units;
    if (!(u.G > 0)) u.G = u.G_from_units();
    const double rho_crit = 3 * std::pow(hubble_100_internal(u), 2) / (8 * M_PI * u.G);
    const bool gas_only = opt.primary[type_gas] && std::count(opt.primary.begin(), opt.primary.end(), true) == 1;
    const bool no_gas = !opt.primary[type_gas];
    const double omega_b = h.cosmology.omega_baryon;
    species_density = rho_crit * (gas_only ? omega_b : no_gas ? h.cosmology.omega0 - omega_b : h.cosmology.omega0);
  }
  std::vector<uint32_t> candidates, linked;
  for (size_t i = 0; i < p.size(); ++i)
    if (opt.primary[p.type[i]]) candidates.push_back(uint32_t(i));
  if (candidates.empty()) throw InputError("FoF: the snapshot holds no particles of the primary types");
  double mean_mass = 0;
  for (uint32_t i : candidates) mean_mass += p.mass[i] / double(candidates.size());
  double rho_select = opt.density_min;
  if (opt.overdensity > 0) {
    if (!(species_density > 0))
      throw InputError("FoF:overdensity needs the cosmology (Omega0, OmegaBaryon, HubbleParam) in the snapshot; "
                       "this one has none: use FoF:density_min instead");
    rho_select = std::max(rho_select, opt.overdensity * species_density);
  }
  for (uint32_t i : candidates)
    if (!density_cut || (i < ng && p.density[i] > rho_select)) linked.push_back(i);
  // Linking length.
  double l = opt.linking_length;
  if (!(l > 0)) {
    double sep = 0;
    if (species_density > 0) sep = std::cbrt(mean_mass / species_density);
    else if (h.box_size > 0) sep = h.box_size / std::cbrt(double(candidates.size()));
    else
      throw InputError("FoF:b needs a mean interparticle separation, which an isolated run without a cosmology does "
                       "not define: give FoF:linking_length");
    l = opt.b * sep;
  }
  cat.linking_length = l;
  cat.linked = linked.size();
  std::string types;
  for (int t = 0; t < num_types; ++t)
    if (opt.primary[t]) {
      if (!types.empty()) types += ',';
      types += std::to_string(t);
    }
  cat.selection = log::format("types %s%s, linking length %g (internal length)", types.c_str(),
                              density_cut ? log::format(", gas with density > %g", rho_select).c_str() : "", l);
  if (linked.empty()) return cat;

  std::vector<Vec3> pos(linked.size());
  for (size_t k = 0; k < linked.size(); ++k) pos[k] = p.pos[linked[k]];
  const std::vector<uint32_t> root = fof_roots(pos, l, h.box_size);
  std::vector<int64_t> group_of(p.size(), -1);  // store index -> provisional group (the root's slot)
  for (size_t k = 0; k < linked.size(); ++k) group_of[linked[k]] = int64_t(root[k]);
  attach_secondaries(p, opt, pos, root, l, h.box_size, group_of);
  cat.groups = measure_groups(p, group_of, linked.size(), opt.min_length, h.box_size);
  return cat;
}

}  // namespace protogal
