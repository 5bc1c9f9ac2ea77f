#include "fof.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <numeric>

#include <sstream>

#include "error.hpp"
#include "log.hpp"
#include "domain.hpp"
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
/// The tree reads `pos` where it is: the caller keeps it, unchanged, while the tree is used.
struct LinkTree {
  // Read by the tree, so kept with it: unit masses, and one softening class (of no
  // softening) for all, a byte a point where a support of its own took four.
  std::vector<double> mass;
  std::vector<uint8_t> softening_class;
  std::vector<double> class_support{0.0};
  Octree tree;
  LinkTree(const std::vector<Vec3>& pos, double l, double box) : mass(pos.size(), 1.0), softening_class(pos.size(), 0) {
    tree.build(pos, mass, softening_class, class_support, 16);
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

/// For each point (wrapped into the box), the smallest index of its component.
std::vector<uint32_t> link_components(const LinkTree& lt, const std::vector<Vec3>& pos, double l) {
  const size_t n = pos.size();
  UnionFind uf(n);
  // Queried in the tree's order, so that one query's neighbours lie near the last one's in
  // the tree and in memory (the tree reads the positions through its order). The roots do
  // not depend on the order: union-find keeps each component's smallest index.
  const uint32_t* order = lt.tree.order().data();
#pragma omp parallel for schedule(dynamic, 256)
  for (size_t k = 0; k < n; ++k) {
    const uint32_t i = order[k];
    lt.neighbours(pos[i], l, [&](uint32_t j, double) {
      if (j > i) uf.unite(i, j);  // each pair is found from both ends; one is enough
    });
  }
  std::vector<uint32_t> root(n);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) root[i] = uf.find(uint32_t(i));
  return root;
}

std::vector<Vec3> wrapped(const std::vector<Vec3>& pos, double box) {
  std::vector<Vec3> w(pos);
  for (auto& x : w)
    for (int d = 0; d < 3; ++d) x[d] = into_box(x[d], box);
  return w;
}

/// What FoF keeps of a particle while it moves to the process that owns its place.
struct FofParticle {
  uint64_t index;  ///< in the whole snapshot's store
  uint64_t id;
  double mass;
  double pos[3];  ///< as read (wrapped only for linking)
  double vel[3];
  uint8_t type;
  uint8_t primary;  ///< 1: linked; 0: a secondary
};

/// A linked particle of another process lent for linking: its index and wrapped position.
struct LinkPoint {
  uint64_t index;
  double x[3];
};

/// A particle's group: the smallest whole-store index of the group's linked particles.
constexpr uint64_t kNoGroup = UINT64_MAX;

/// A member on its way to the process that measures its group.
struct Member {
  uint64_t group;
  FofParticle p;
};

/// One measured group without its member lists (gathered on rank 0).
struct GroupSummary {
  uint64_t len;
  double mass;
  double pos[3], vel[3];
  uint64_t len_type[num_types];
  double mass_type[num_types];
};

Vec3 vec(const double x[3]) { return Vec3(x[0], x[1], x[2]); }

double distance2_to_box(const double x[3], const Box& b) {
  double r2 = 0;
  for (int d = 0; d < 3; ++d) {
    const double e = std::max({b.lo[d] - x[d], 0.0, x[d] - b.hi[d]});
    r2 += e * e;
  }
  return r2;
}

/// Tight boxes around a process's points: the tree's nodes of at most n/256 points.
std::vector<Box> covering_boxes(const Octree& tree) {
  std::vector<Box> out;
  for (uint32_t g : tree.groups(int(std::max<size_t>(16, tree.size() / 256)))) {
    const OctreeNode& n = tree.nodes()[g];
    Box b;
    for (int d = 0; d < 3; ++d) {
      b.lo[d] = n.walk.lo[d];
      b.hi[d] = n.walk.hi[d];
    }
    out.push_back(b);
  }
  return out;
}

/// Measures the groups of the n particles particle(k) (group_of(k): its group, or none), as
/// one process would: members in store order, the centre of mass by the minimum image
/// about the first.
template <class Particle, class Group>
void measure_groups(size_t n, Particle&& particle, Group&& group_of, size_t min_length, double box,
                    std::vector<GroupSummary>& out, std::vector<uint64_t>& indices, std::vector<uint64_t>& ids) {
  struct Slot {
    uint64_t group, index;
    uint32_t k;
  };
  std::vector<Slot> m;
  for (size_t k = 0; k < n; ++k)
    if (const uint64_t g = group_of(k); g != kNoGroup) m.push_back(Slot{g, particle(k).index, uint32_t(k)});
  std::sort(m.begin(), m.end(),
            [](const Slot& a, const Slot& b) { return a.group != b.group ? a.group < b.group : a.index < b.index; });
  for (size_t a = 0, b = 0; a < m.size(); a = b) {
    for (b = a; b < m.size() && m[b].group == m[a].group; ++b) {}
    if (b - a < min_length) continue;
    GroupSummary g{};
    Vec3 pos = Vec3::Zero(), vel = Vec3::Zero();
    const Vec3 ref = vec(particle(m[a].k).pos);
    for (size_t j = a; j < b; ++j) {
      const FofParticle& x = particle(m[j].k);
      Vec3 d = vec(x.pos) - ref;
      for (int c = 0; c < 3; ++c) d[c] = nearest_image(d[c], box);
      g.len++;
      g.mass += x.mass;
      pos += x.mass * d;
      vel += x.mass * vec(x.vel);
      g.len_type[x.type]++;
      g.mass_type[x.type] += x.mass;
      indices.push_back(x.index);
      ids.push_back(x.id);
    }
    pos = ref + pos / g.mass;
    vel /= g.mass;
    for (int c = 0; c < 3; ++c) {
      g.pos[c] = into_box(pos[c], box);
      g.vel[c] = vel[c];
    }
    out.push_back(g);
  }
}

/// Steps 2 to 5 of find_groups on one process of R: for each of its own particles (in store
/// order; primary ones linked, secondaries attached) the group's label, the smallest
/// whole-store index of its linked particles, or kNoGroup.
std::vector<uint64_t> link_groups(const std::vector<FofParticle>& own, double l, double box,
                                  const ProcessGroup& processes) {
  const int R = processes.size();
  auto wrapped_pos = [&](size_t k) {
    Vec3 x;
    for (int d = 0; d < 3; ++d) x[d] = into_box(own[k].pos[d], box);
    return x;
  };
  std::vector<uint32_t> own_linked, own_secondary;
  std::vector<Vec3> all_pos;  // wrapped: the own linked particles, then the lent ones
  std::vector<uint64_t> all_index;
  for (size_t k = 0; k < own.size(); ++k) {
    if (own[k].primary) {
      own_linked.push_back(uint32_t(k));
      all_pos.push_back(wrapped_pos(k));
      all_index.push_back(own[k].index);
    } else {
      own_secondary.push_back(uint32_t(k));
    }
  }
  const size_t n_own = own_linked.size();

  // 2. Each process lends the others its linked particles within l of their boxes (tight
  //    boxes around all their particles): every pair closer than l then meets on some process.
  std::vector<std::vector<uint32_t>> lent(static_cast<size_t>(R));  // own linked positions lent to each process
  if (R > 1) {
    std::vector<Box> mine_boxes;
    std::vector<int64_t> linked_slot(own.size(), -1);  // own particle -> its place in all_pos
    for (size_t k = 0; k < n_own; ++k) linked_slot[own_linked[k]] = int64_t(k);
    std::vector<Vec3> own_pos;  // wrapped, every own particle: the boxes cover the secondaries too
    std::unique_ptr<LinkTree> own_tree;
    if (!own.empty()) {
      own_pos.resize(own.size());
      for (size_t k = 0; k < own.size(); ++k) own_pos[k] = wrapped_pos(k);
      own_tree = std::make_unique<LinkTree>(own_pos, l, box);
      mine_boxes = covering_boxes(own_tree->tree);
    }
    std::vector<size_t> box_counts;
    const std::vector<Box> boxes = processes.all_gather(mine_boxes, &box_counts);
    std::vector<uint8_t> mark(n_own);
    size_t first_box = 0;
    for (int r = 0; r < R && own_tree; first_box += box_counts[size_t(r)], ++r) {
      if (r == processes.rank()) continue;
      std::fill(mark.begin(), mark.end(), 0);
      const auto& order = own_tree->tree.order();
      for (size_t b = first_box; b < first_box + box_counts[size_t(r)]; ++b)
        own_tree->tree.for_each_sph_near_box(boxes[b].lo, boxes[b].hi, l, false,
                                             [&](uint32_t k, double x, double y, double z) {
                                               const double at[3] = {x, y, z};
                                               const int64_t slot = linked_slot[order[k]];
                                               if (slot >= 0 && distance2_to_box(at, boxes[b]) <= l * l)
                                                 mark[size_t(slot)] = 1;
                                             });
      for (size_t k = 0; k < n_own; ++k)
        if (mark[k]) lent[size_t(r)].push_back(uint32_t(k));
    }
  }
  std::vector<size_t> borrowed_from;  // lent particles received from each process
  {
    std::vector<std::vector<LinkPoint>> send(static_cast<size_t>(R));
    for (int r = 0; r < R; ++r)
      for (uint32_t k : lent[size_t(r)]) {
        LinkPoint q{all_index[k], {all_pos[k][0], all_pos[k][1], all_pos[k][2]}};
        send[size_t(r)].push_back(q);
      }
    for (const LinkPoint& q : processes.all_to_all(send, &borrowed_from)) {
      all_pos.push_back(vec(q.x));
      all_index.push_back(q.index);
    }
  }
  // 3. Link on each process; a component's label is the smallest store index it holds.
  const LinkTree link_tree(all_pos, l, box);
  const std::vector<uint32_t> root = link_components(link_tree, all_pos, l);
  std::vector<uint64_t> label(all_pos.size(), UINT64_MAX);
  for (size_t k = 0; k < all_pos.size(); ++k) label[root[k]] = std::min(label[root[k]], all_index[k]);
  // 4. Labels flow both ways between each lent particle and its owner until every copy
  //    of a group agrees on the smallest index.
  for (int round = 0;; ++round) {
    bool changed = false;
    std::vector<std::vector<uint64_t>> back(static_cast<size_t>(R));
    for (size_t r = 0, k = n_own; r < size_t(R); ++r)
      for (size_t c = 0; c < borrowed_from[r]; ++c, ++k) back[r].push_back(label[root[k]]);
    const std::vector<uint64_t> to_owner = processes.all_to_all(back);
    size_t at = 0;
    for (int r = 0; r < R; ++r)
      for (uint32_t k : lent[size_t(r)]) {
        uint64_t& mine_label = label[root[k]];
        if (to_owner[at] < mine_label) {
          mine_label = to_owner[at];
          changed = true;
        }
        ++at;
      }
    std::vector<std::vector<uint64_t>> forth(static_cast<size_t>(R));
    for (int r = 0; r < R; ++r)
      for (uint32_t k : lent[size_t(r)]) forth[size_t(r)].push_back(label[root[k]]);
    const std::vector<uint64_t> to_borrower = processes.all_to_all(forth);
    for (size_t c = 0; c < to_borrower.size(); ++c) {
      uint64_t& copy_label = label[root[n_own + c]];
      if (to_borrower[c] < copy_label) {
        copy_label = to_borrower[c];
        changed = true;
      }
    }
    if (!processes.any(changed)) break;
    if (round > 4 * R + 64) throw std::logic_error("friends-of-friends: group labels did not settle across processes");
  }

  // 5. Members go to the process that measures their group (label mod R), secondaries to
  //    the group of their nearest linked particle within l.
  std::vector<uint64_t> group(own.size(), kNoGroup);
  for (size_t k = 0; k < n_own; ++k) group[own_linked[k]] = label[root[k]];
#pragma omp parallel for schedule(dynamic, 256)
  for (size_t s = 0; s < own_secondary.size(); ++s) {
    double best = HUGE_VAL;
    int64_t best_k = -1;
    link_tree.neighbours(wrapped_pos(own_secondary[s]), l, [&](uint32_t k, double r2) {
      if (r2 < best || (r2 == best && all_index[k] < all_index[size_t(best_k)])) {
        best = r2;
        best_k = k;
      }
    });
    if (best_k >= 0) group[own_secondary[s]] = label[root[size_t(best_k)]];
  }
  return group;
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

/// What FoF links on this process and how far: the primary particles (of the gas, those
/// above the density threshold where one is set), the linking length, and the catalogue's
/// description of the choice.
struct LinkSelection {
  std::vector<uint32_t> linked;  ///< in this share's store
  uint64_t n_linked = 0;         ///< on all processes
  double l = 0;                  ///< internal length (comoving)
  std::string description;
};

LinkSelection select_linked(const SnapshotShare& share, const FofOptions& opt, const ProcessGroup& processes) {
  const ParticleStore& p = share.snap.particles;
  const SnapshotHeader& h = share.snap.header;
  const double box = h.box_size;
  const bool density_cut = opt.overdensity > 0 || opt.density_min > 0;
  LinkSelection out;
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
  const uint64_t n_candidates = processes.sum(uint64_t(candidates.size()));
  if (n_candidates == 0) throw InputError("FoF: the snapshot holds no particles of the primary types");
  // Summed in the order of the whole store (type by type, each through the processes in
  // turn), so the linking length has the bits of a one-process run.
  double mean_mass = 0;
  for (int t = 0; t < num_types; ++t)
    if (opt.primary[t] && share.total[t] > 0)
      mean_mass = processes.in_rank_order(mean_mass, [&](double v) {
        for (uint32_t i : candidates)
          if (p.type[i] == t) v += p.mass[i] / double(n_candidates);
        return v;
      });
  double rho_select = opt.density_min;
  if (opt.overdensity > 0) {
    if (!(species_density > 0))
      throw InputError("FoF:overdensity needs the cosmology (Omega0, OmegaBaryon, HubbleParam) in the snapshot; "
                       "this one has none: use FoF:density_min instead");
    rho_select = std::max(rho_select, opt.overdensity * species_density);
  }
  const size_t ng = size_t(std::count(p.type.begin(), p.type.end(), uint8_t(type_gas)));
  for (uint32_t i : candidates)
    if (!density_cut || (i < ng && p.density[i] > rho_select)) linked.push_back(i);
  // Linking length.
  double l = opt.linking_length;
  if (!(l > 0)) {
    double sep = 0;
    if (species_density > 0) sep = std::cbrt(mean_mass / species_density);
    else if (box > 0) sep = box / std::cbrt(double(n_candidates));
    else
      throw InputError("FoF:b needs a mean interparticle separation, which an isolated run without a cosmology does "
                       "not define: give FoF:linking_length");
    l = opt.b * sep;
  }
  if (box > 0 && l >= 0.5 * box) throw InputError("friends-of-friends: the linking length must be below half the box");
  out.l = l;
  out.n_linked = processes.sum(uint64_t(linked.size()));
  std::string types;
  for (int t = 0; t < num_types; ++t)
    if (opt.primary[t]) {
      if (!types.empty()) types += ',';
      types += std::to_string(t);
    }
  out.description = log::format("types %s%s, linking length %g (internal length)", types.c_str(),
                                density_cut ? log::format(", gas with density > %g", rho_select).c_str() : "", l);
  out.linked = std::move(linked);
  return out;
}

/// Step 1 of find_groups: every linked particle and every secondary goes to the process that
/// owns its place on the curve; each process then holds its particles in store order. What
/// is copied of the snapshot is its IDs, masses, positions, velocities and types (FoF's own
/// copy); the share's particles are dropped on the way, its other fields first.
std::vector<FofParticle> own_particles(SnapshotShare& share, const FofOptions& opt, std::vector<uint32_t> linked,
                                       const ProcessGroup& processes) {
  const ParticleStore& p = share.snap.particles;
  const double box = share.snap.header.box_size;
  {
    ParticleStore& store = share.snap.particles;
    std::vector<Vec3>().swap(store.acc);
    std::vector<double>().swap(store.pot);
    std::vector<uint8_t>().swap(store.softening_class);
    std::vector<int8_t>().swap(store.time_bin);
    for (std::vector<double>* gas_field : store.gas_arrays()) std::vector<double>().swap(*gas_field);
  }
  std::vector<uint8_t> role(p.size(), 0);  // 1: linked, 2: secondary
  for (uint32_t i : linked) role[i] = 1;
  for (size_t i = 0; i < p.size(); ++i)
    if (opt.secondary[p.type[i]] && !opt.primary[p.type[i]]) role[i] = 2;
  std::vector<FofParticle> mine;
  mine.reserve(p.size() - size_t(std::count(role.begin(), role.end(), uint8_t(0))));
  for (size_t i = 0; i < p.size(); ++i) {  // in store order, so in whole-store order
    if (!role[i]) continue;
    FofParticle q{};
    q.index = share.whole_index(i);
    q.id = p.id[i];
    q.mass = p.mass[i];
    for (int d = 0; d < 3; ++d) {
      q.pos[d] = p.pos[i][d];
      q.vel[d] = p.vel[i][d];
    }
    q.type = p.type[i];
    q.primary = role[i] == 1;
    mine.push_back(q);
  }
  // What is left is FoF's own copy: the snapshot's particles, with every field the file
  // had, would be the largest array of the rest.
  std::vector<uint8_t>().swap(role);
  std::vector<uint32_t>().swap(linked);
  share.snap.particles = ParticleStore{};
  std::vector<double>().swap(share.snap.electron_abundance);
  std::vector<FofParticle> own;
  {
    std::vector<Vec3> wpos(mine.size());
    for (size_t k = 0; k < mine.size(); ++k)
      for (int d = 0; d < 3; ++d) wpos[k][d] = into_box(mine[k].pos[d], box);
    const KeyCube cube = KeyCube::around(wpos, box, processes);
    std::vector<uint64_t> keys(mine.size());
    for (size_t k = 0; k < mine.size(); ++k) keys[k] = cube.key(wpos[k]);
    const Domain domain = Domain::balanced(cube, keys, std::vector<uint64_t>(keys.size(), 1), processes);
    std::vector<int> dest(keys.size());
    for (size_t k = 0; k < keys.size(); ++k) dest[k] = domain.owner(keys[k]);
    std::vector<size_t> from;
    own = send_to_owners(std::move(mine), dest, processes, &from);
    merge_runs(own, from, [](const FofParticle& a, const FofParticle& b) { return a.index < b.index; });
  }
  return own;
}

/// The groups one process measures, without their member lists' gathering.
struct MeasuredGroups {
  std::vector<GroupSummary> summaries;
  std::vector<uint64_t> indices, ids;  ///< the members of each group in turn
};

/// Steps 2 to 5: each own particle's group (link_groups), then the groups measured where
/// their members meet: on several processes a group's members go to process group % R. The
/// linking's arrays (the positions, the trees, the labels) are gone again before that.
MeasuredGroups measure_own_groups(std::vector<FofParticle> own, double l, double box, size_t min_length,
                                  const ProcessGroup& processes) {
  const int R = processes.size();
  std::vector<uint64_t> group = link_groups(own, l, box, processes);
  MeasuredGroups out;
  if (R > 1) {
    // Made in the order of their destinations, at their number, and measured where they
    // arrive: a copy grown member by member, sorted again for the send and copied back
    // into `own` held the members three times at the peak of a run.
    std::vector<size_t> counts(size_t(R), 0), next(size_t(R), 0);
    for (uint64_t g : group)
      if (g != kNoGroup) ++counts[g % uint64_t(R)];
    for (size_t r = 1; r < size_t(R); ++r) next[r] = next[r - 1] + counts[r - 1];
    std::vector<Member> members(next.back() + counts.back());
    for (size_t k = 0; k < own.size(); ++k)
      if (group[k] != kNoGroup) members[next[group[k] % uint64_t(R)]++] = Member{group[k], own[k]};
    std::vector<FofParticle>().swap(own);
    std::vector<uint64_t>().swap(group);
    members = processes.all_to_all(members, counts);
    measure_groups(
        members.size(), [&](size_t k) -> const FofParticle& { return members[k].p; },
        [&](size_t k) { return members[k].group; }, min_length, box, out.summaries, out.indices, out.ids);
  } else {
    measure_groups(
        own.size(), [&](size_t k) -> const FofParticle& { return own[k]; }, [&](size_t k) { return group[k]; },
        min_length, box, out.summaries, out.indices, out.ids);
  }
  std::vector<FofParticle>().swap(own);  // a parameter may live on to the end of the caller's expression
  return out;
}

/// Step 6: the catalogue's groups on rank 0, ordered by decreasing length, then mass, then
/// smallest member ID.
std::vector<FofGroup> gathered_groups(const MeasuredGroups& measured, const ProcessGroup& processes) {
  std::vector<FofGroup> groups;
  const std::vector<GroupSummary> all_summaries = processes.gather(measured.summaries);
  const std::vector<uint64_t> all_indices = processes.gather(measured.indices), all_ids = processes.gather(measured.ids);
  size_t at = 0;
  for (const GroupSummary& s : all_summaries) {
    FofGroup g;
    g.len = s.len;
    g.mass = s.mass;
    g.pos = vec(s.pos);
    g.vel = vec(s.vel);
    for (int t = 0; t < num_types; ++t) {
      g.len_type[t] = s.len_type[t];
      g.mass_type[t] = s.mass_type[t];
    }
    g.members.assign(all_indices.begin() + long(at), all_indices.begin() + long(at + s.len));
    g.ids.assign(all_ids.begin() + long(at), all_ids.begin() + long(at + s.len));
    at += s.len;
    groups.push_back(std::move(g));
  }
  std::sort(groups.begin(), groups.end(), [](const FofGroup& a, const FofGroup& b) {
    if (a.len != b.len) return a.len > b.len;
    if (a.mass != b.mass) return a.mass > b.mass;
    return a.ids.front() < b.ids.front();
  });
  return groups;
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

FofOptions FofOptions::for_snapshot(const std::array<uint64_t, num_types>& counts) const {
  if (!primary_auto) return *this;
  FofOptions o = *this;
  o.primary = {};
  o.primary[counts[type_dm] > 0 ? type_dm : type_gas] = true;
  return o;
}

std::vector<uint32_t> fof_roots(const std::vector<Vec3>& pos_in, double l, double box) {
  if (pos_in.empty()) return {};
  if (!(l > 0)) throw InputError("friends-of-friends: the linking length must be > 0");
  if (box > 0 && l >= 0.5 * box) throw InputError("friends-of-friends: the linking length must be below half the box");
  const std::vector<Vec3> pos = wrapped(pos_in, box);
  return link_components(LinkTree(pos, l, box), pos, l);
}

FofCatalogue find_groups(const Snapshot& snap, const FofOptions& opt) {
  const ProcessGroup one;
  return find_groups(SnapshotShare::whole(snap), opt, one);
}

FofCatalogue find_groups(SnapshotShare share, const FofOptions& opt, const ProcessGroup& processes) {
  const double box = share.snap.header.box_size;
  LinkSelection selection = select_linked(share, opt, processes);
  FofCatalogue cat;
  cat.linking_length = selection.l;
  cat.linked = selection.n_linked;
  cat.selection = selection.description;
  if (cat.linked == 0) return cat;
  std::vector<FofParticle> own = own_particles(share, opt, std::move(selection.linked), processes);
  const MeasuredGroups measured = measure_own_groups(std::move(own), selection.l, box, opt.min_length, processes);
  cat.groups = gathered_groups(measured, processes);
  return cat;
}

}  // namespace protogal
