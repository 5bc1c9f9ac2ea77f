// Tree gravity on several processes (Gravity::compute with a ProcessGroup) against one
// process on the same particles: the bound, p99 of |a_R - a_1| / |a_1| <= 1e-3 at
// theta = 0.5, on a King model (a dense core in a wide halo), with every particle active and
// with 30%, Barnes-Hut and the relative criterion, and in a periodic box with TreePM (the
// King model in a uniform background), and TreePM's mesh in slabs against one process's
// whole mesh; on several processes as many interactions as one process's walk (the top
// tree's); and on one process the bits of the one-process walk. Run by mpi_unit.sh alone and on 2, 3 and 4 processes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numeric>

#include "domain.hpp"
#include "gravity.hpp"
#include "king.hpp"
#include "periodic.hpp"
#include "pm.hpp"
#include "processes.hpp"

using namespace protogal;

extern const ProcessGroup* group;

namespace {

GravityParams params(double theta, OpeningCriterion opening) {
  GravityParams g;
  g.theta = theta;
  g.opening = opening;
  g.softening.fill(0.01);
  return g;
}

/// The particles this process owns under the decomposition of the whole set `all`, in
/// store order, and their indices in it.
ParticleStore my_particles(const ParticleStore& all, std::vector<size_t>& index, KeyCube& cube_out) {
  std::vector<Vec3> mine;
  std::vector<size_t> candidates;
  for (size_t i = 0; i < all.size(); ++i)  // dealt out in turn, as if each process read a share
    if (int(i % size_t(group->size())) == group->rank()) {
      mine.push_back(all.pos[i]);
      candidates.push_back(i);
    }
  // The simulator's cube (Simulation::redistribute): the particles' cube doubled.
  const KeyCube cube = KeyCube::around(mine, 0, *group).doubled();
  std::vector<uint64_t> keys;
  for (const Vec3& x : mine) keys.push_back(cube.key(x));
  const Domain d = Domain::balanced(cube, keys, std::vector<uint64_t>(keys.size(), 1), *group);
  cube_out = cube;
  index.clear();
  for (size_t i = 0; i < all.size(); ++i)
    if (d.owner(cube.key(all.pos[i])) == group->rank()) index.push_back(i);
  ParticleStore p;
  p.resize(index.size(), 0);
  for (size_t k = 0; k < index.size(); ++k) {
    const size_t i = index[k];
    p.type[k] = all.type[i];
    p.id[k] = all.id[i];
    p.mass[k] = all.mass[i];
    p.pos[k] = all.pos[i];
    p.vel[k] = all.vel[i];
    p.acc[k] = all.acc[i];
    p.softening_class[k] = all.softening_class[i];
  }
  return p;
}

struct Comparison {
  double p99 = 0, max = 0;
  double potential_energy_1 = 0, potential_energy_R = 0;
  bool identical = true;
  double imported = 0;  ///< the particles of other processes' trees each imported, over all of theirs
  double interactions = 0;  ///< all processes' interactions over one process's
};

/// One process's forces on every particle of `all`, then the R processes' on theirs; the
/// relative differences of every active particle, gathered.
Comparison compare(ParticleStore all, const GravityParams& gp, double active_fraction, double box = 0) {
  std::vector<uint32_t> active_all;
  for (size_t i = 0; i < all.size(); ++i)
    if (double((i * 2654435761u) % 1000) < 1000 * active_fraction) active_all.push_back(uint32_t(i));
  Gravity one(gp);
  one.set_periodic(box);
  Octree tree;
  one.build_tree(tree, all, gp.static_frame());
  // The relative criterion reads the previous accelerations: a first Barnes-Hut pass.
  std::vector<uint32_t> every(all.size());
  std::iota(every.begin(), every.end(), 0u);
  one.compute(all, tree, every, false);
  const ParticleStore before = all;
  const GravityStats one_stats = one.compute(all, tree, active_all, true);

  std::vector<size_t> index;
  KeyCube cube;
  ParticleStore mine = my_particles(before, index, cube);
  std::vector<uint32_t> active;
  std::vector<size_t> active_index;
  for (size_t k = 0; k < index.size(); ++k)
    if (std::binary_search(active_all.begin(), active_all.end(), uint32_t(index[k]))) {
      active.push_back(uint32_t(k));
      active_index.push_back(index[k]);
    }
  Gravity several(gp);
  several.set_periodic(box);
  Octree own_tree;
  own_tree.set_root_cube(cube.centre, cube.side);  // the cells of the one-process tree, in one domain each
  several.build_tree(own_tree, mine, gp.static_frame());
  const GravityStats stats = several.compute(mine, own_tree, active, true, *group);

  Comparison c;
  std::vector<double> err;
  for (size_t a = 0; a < active.size(); ++a) {
    const Vec3& ar = mine.acc[active[a]];
    const Vec3& a1 = all.acc[active_index[a]];
    err.push_back((ar - a1).norm() / a1.norm());
    c.identical &= ar == a1 && mine.pot[active[a]] == all.pot[active_index[a]];
  }
  std::vector<double> every_err = group->all_gather(err);
  std::sort(every_err.begin(), every_err.end());
  c.p99 = every_err[size_t(0.99 * double(every_err.size()))];
  c.max = every_err.back();
  for (uint32_t i : active_all) c.potential_energy_1 += 0.5 * all.mass[i] * all.pot[i];
  c.potential_energy_R = group->in_rank_order(0.0, [&](double s) {
    for (uint32_t k : active) s += 0.5 * mine.mass[k] * mine.pot[k];
    return s;
  });
  if (group->size() > 1)
    c.imported = double(group->sum(stats.imported_particles)) / double((group->size() - 1) * all.size());
  c.interactions = double(group->sum(stats.node_interactions + stats.particle_interactions)) /
                   double(one_stats.node_interactions + one_stats.particle_interactions);
  if (group->is_root())
    std::printf("%d processes, %zu active: p99 |a_R - a_1| / |a_1| = %.2e, max %.2e; imported %.3f of the others' particles; "
                "interactions %.4f of one process's\n",
                group->size(), active_all.size(), c.p99, c.max, c.imported, c.interactions);
  return c;
}

}  // namespace

TEST(GravityProcesses, KingModelForcesAsOneProcessWithinTheTreeError) {
  for (double fraction : {1.0, 0.3}) {
    const Comparison c = compare(king_particles(20000), params(0.5, OpeningCriterion::barnes_hut), fraction);
    EXPECT_LE(c.p99, 1e-3) << "active fraction " << fraction << " (max " << c.max << ")";
    EXPECT_NEAR(c.potential_energy_R, c.potential_energy_1, 1e-4 * std::fabs(c.potential_energy_1));
    // What the groups can open of the others' trees: 0.36-0.59 of their particles at this N
    // (20 000) and theta; a walk that imported the whole of them would give 1.
    EXPECT_LT(c.imported, 0.7);
    // The top tree makes the walk that of the one tree: 1.000-1.011 of one process's
    // interactions on 2 to 4 processes.
    EXPECT_NEAR(c.interactions, 1.0, 0.03);
    if (group->size() == 1) {
      EXPECT_TRUE(c.identical) << "one process: the bits of the one-process walk";
    }
  }
}

TEST(GravityProcesses, RelativeCriterionAsOneProcessWithinTheTreeError) {
  const Comparison c = compare(king_particles(20000), params(0.5, OpeningCriterion::relative), 1.0);
  EXPECT_LE(c.p99, 1e-3) << "max " << c.max;
  EXPECT_NEAR(c.potential_energy_R, c.potential_energy_1, 1e-4 * std::fabs(c.potential_energy_1));
  EXPECT_NEAR(c.interactions, 1.0, 0.03);
}

namespace {
/// The King model's core in a box 20 times its King radius, in a uniform background of as
/// many particles.
ParticleStore king_in_a_box(double box) {
  ParticleStore king = king_particles(10000);
  ParticleStore all;
  all.resize(2 * king.size(), 0);
  uint64_t state = 12345;
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / 9007199254740992.0;
  };
  for (size_t i = 0; i < all.size(); ++i) {
    const size_t k = i % king.size();
    all.type[i] = type_dm;
    all.id[i] = i + 1;
    all.mass[i] = king.mass[k];
    for (int d = 0; d < 3; ++d)
      all.pos[i][d] = i < king.size() ? into_box(king.pos[k][d] + 0.5 * box, box) : box * uniform();
  }
  return all;
}
}  // namespace

TEST(GravityProcesses, TreePmInAPeriodicBoxAsOneProcessWithinTheTreeError) {
  // The short-range walk through the faces and the mesh of all processes.
  const double box = 20;
  const ParticleStore all = king_in_a_box(box);
  for (double fraction : {1.0, 0.3}) {
    const Comparison c = compare(all, params(0.5, OpeningCriterion::barnes_hut), fraction, box);
    EXPECT_LE(c.p99, 1e-3) << "active fraction " << fraction << " (max " << c.max << ")";
    EXPECT_NEAR(c.potential_energy_R, c.potential_energy_1, 1e-4 * std::fabs(c.potential_energy_1));
    EXPECT_NEAR(c.interactions, 1.0, 0.03);
    if (group->size() == 1) {
      EXPECT_TRUE(c.identical) << "one process: the bits of the one-process walk";
    }
  }
}

TEST(GravityProcesses, MeshInSlabsGivesTheOneProcessMeshToRounding) {
  // The long-range part alone: each process holds a slab of the mesh's planes, and the
  // particles' forces and potentials must be those of one process's whole mesh, to rounding
  // (the mass is added in another order, and each particle's value from two slabs in parts).
  const double box = 20;
  const ParticleStore all = king_in_a_box(box);
  const ParticleMesh whole(32, box, 1.0, 1.25 * box / 32);
  std::vector<uint32_t> every(all.size());
  std::iota(every.begin(), every.end(), 0u);
  std::vector<Vec3> acc1(all.size(), Vec3::Zero());
  std::vector<double> pot1(all.size(), 0.0);
  whole.add_long_range(all, every, acc1, pot1, ProcessGroup());
  std::vector<size_t> index;
  KeyCube cube;
  const ParticleStore mine = my_particles(all, index, cube);
  const ParticleMesh slabs(32, box, 1.0, 1.25 * box / 32);
  std::vector<uint32_t> own(mine.size());
  std::iota(own.begin(), own.end(), 0u);
  std::vector<Vec3> acc(mine.size(), Vec3::Zero());
  std::vector<double> pot(mine.size(), 0.0);
  slabs.add_long_range(mine, own, acc, pot, *group);
  double acc_scale = 0, pot_scale = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    acc_scale = std::max(acc_scale, acc1[i].norm());
    pot_scale = std::max(pot_scale, std::fabs(pot1[i]));
  }
  std::vector<double> worst{0.0, 0.0};
  for (size_t k = 0; k < index.size(); ++k) {
    worst[0] = std::max(worst[0], (acc[k] - acc1[index[k]]).norm() / acc_scale);
    worst[1] = std::max(worst[1], std::fabs(pot[k] - pot1[index[k]]) / pot_scale);
  }
  group->max(worst);
  if (group->is_root())
    std::printf("%d processes, mesh in slabs: largest |a_R - a_1| %.1e and |phi_R - phi_1| %.1e of the largest value\n",
                group->size(), worst[0], worst[1]);
  EXPECT_LE(worst[0], 1e-12) << "acceleration";
  EXPECT_LE(worst[1], 1e-12) << "potential";
  if (group->size() == 1) {
    EXPECT_EQ(worst[0], 0.0);
    EXPECT_EQ(worst[1], 0.0);
  }
}
