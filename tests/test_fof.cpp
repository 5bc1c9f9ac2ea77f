// Friends-of-friends: identical partitions to a brute-force O(N^2) search on random sets
// (isolated and periodic), exact recovery of planted Plummer clumps in a uniform background
// (with gas attached as secondaries), the density pre-selection, and the catalogue's layout.
#include <gsl/gsl_rng.h>
#include <gtest/gtest.h>

#include <map>
#include <numeric>
#include <set>

#include "error.hpp"
#include "fof.hpp"
#include "fof_catalogue.hpp"
#include "hdf5_util.hpp"
#include "placement.hpp"
#include "sim_fixture.hpp"
#include "test_util.hpp"

using namespace protogal;

namespace {

/// Connected components of the "closer than l" graph by brute force, as the smallest member.
std::vector<uint32_t> brute_force_roots(const std::vector<Vec3>& pos, double l, double box) {
  const size_t n = pos.size();
  std::vector<uint32_t> label(n);
  std::iota(label.begin(), label.end(), 0u);
  std::function<uint32_t(uint32_t)> find = [&](uint32_t x) { return label[x] == x ? x : label[x] = find(label[x]); };
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      Vec3 d = pos[i] - pos[j];
      if (box > 0)
        for (int k = 0; k < 3; ++k) d[k] -= box * std::round(d[k] / box);
      if (d.squaredNorm() < l * l) {
        uint32_t a = find(uint32_t(i)), b = find(uint32_t(j));
        if (a != b) label[std::max(a, b)] = std::min(a, b);
      }
    }
  for (size_t i = 0; i < n; ++i) label[i] = find(uint32_t(i));
  return label;
}

}  // namespace

TEST(FriendsOfFriends, SameGroupsAsBruteForce) {
  Rng rng(11);
  for (double box : {0.0, 1.0}) {
    std::vector<Vec3> pos(3000);
    // Clustered: half uniform, half in a few Gaussian blobs, some straddling the box edge.
    for (size_t i = 0; i < pos.size(); ++i) {
      if (i % 2) {
        pos[i] = Vec3(gsl_rng_uniform(rng.get()), gsl_rng_uniform(rng.get()), gsl_rng_uniform(rng.get()));
      } else {
        const Vec3 c = Vec3(0.02, 0.5, 0.5) + Vec3(0.3, 0.2, 0.1) * double(i % 7);
        pos[i] = c + 0.03 * Vec3(gsl_rng_uniform(rng.get()) - 0.5, gsl_rng_uniform(rng.get()) - 0.5,
                                 gsl_rng_uniform(rng.get()) - 0.5);
        if (box > 0)
          for (int k = 0; k < 3; ++k) pos[i][k] -= std::floor(pos[i][k]);
      }
    }
    for (double l : {0.01, 0.03, 0.06}) {
      const auto fast = fof_roots(pos, l, box), slow = brute_force_roots(pos, l, box);
      ASSERT_EQ(fast, slow) << "box " << box << ", l " << l;
      EXPECT_LT(std::set<uint32_t>(fast.begin(), fast.end()).size(), pos.size()) << "some particles must link";
    }
  }
}

TEST(FriendsOfFriends, PlantedPlummerClumpsRecoveredExactly) {
  // Five truncated Plummer clumps (scale a = 1, r < 1.5 a) of dark matter, each with a few
  // gas particles inside it, in a uniform dark-matter background kept 2.5 a away from
  // them. Linking length 0.8 a: every clump percolates (its edge spacing is ~0.5 a), the
  // background (mean separation ~4 a) links with nothing.
  Rng rng(5);
  Snapshot s;
  ParticleStore& p = s.particles;
  const std::vector<Vec3> centres = {{0, 0, 0}, {20, 0, 0}, {0, 25, 0}, {-15, -15, 10}, {8, 8, -22}};
  const std::vector<size_t> sizes = {400, 300, 250, 200, 150};
  std::vector<Vec3> gas, dm;
  std::vector<int> dm_clump, gas_clump;
  for (size_t c = 0; c < centres.size(); ++c) {
    for (size_t k = 0; k < sizes[c] + 20; ++k) {
      Vec3 x;
      do {  // Plummer radii by inversion, truncated by rejection
        const double q = gsl_rng_uniform_pos(rng.get());
        x = random_direction(rng.get()) / std::sqrt(std::pow(q, -2.0 / 3.0) - 1);
      } while (x.norm() > 1.5);
      if (k < sizes[c]) {
        dm.push_back(centres[c] + x);
        dm_clump.push_back(int(c));
      } else {
        gas.push_back(centres[c] + 0.5 * x);
        gas_clump.push_back(int(c));
      }
    }
  }
  for (int k = 0; k < 3000; ++k) {
    const Vec3 x = 60 * Vec3(gsl_rng_uniform(rng.get()), gsl_rng_uniform(rng.get()), gsl_rng_uniform(rng.get())) -
                   Vec3(30, 30, 30);
    bool far = true;
    for (const auto& c : centres) far &= (x - c).norm() > 4.0;
    if (!far) continue;
    dm.push_back(x);
    dm_clump.push_back(-1);
  }
  p.resize(gas.size() + dm.size(), gas.size());
  for (size_t i = 0; i < p.size(); ++i) {
    const bool g = i < gas.size();
    p.type[i] = g ? type_gas : type_dm;
    p.id[i] = 1000 + i;
    p.mass[i] = g ? 0.1 : 1.0;
    p.pos[i] = g ? gas[i] : dm[i - gas.size()];
    p.vel[i] = Vec3(1, 2, 3);
  }
  FofOptions opt;
  opt.primary[type_dm] = true;
  opt.secondary[type_gas] = true;
  opt.linking_length = 0.8;
  opt.min_length = 10;
  const FofCatalogue cat = find_groups(s, opt);
  ASSERT_EQ(cat.groups.size(), centres.size());
  for (size_t g = 0; g < cat.groups.size(); ++g) {
    // Sorted by decreasing length: group g is clump g.
    std::set<uint32_t> expected;
    for (size_t i = 0; i < dm.size(); ++i)
      if (dm_clump[i] == int(g)) expected.insert(uint32_t(gas.size() + i));
    for (size_t i = 0; i < gas.size(); ++i)
      if (gas_clump[i] == int(g)) expected.insert(uint32_t(i));
    const std::set<uint32_t> got(cat.groups[g].members.begin(), cat.groups[g].members.end());
    EXPECT_EQ(got, expected) << "clump " << g;
    EXPECT_EQ(cat.groups[g].len_type[type_gas], 20u);
    EXPECT_EQ(cat.groups[g].len_type[type_dm], sizes[g]);
    EXPECT_REL_NEAR(cat.groups[g].mass, double(sizes[g]) + 2.0, 1e-12);
    EXPECT_LT((cat.groups[g].pos - centres[g]).norm(), 0.3);
    EXPECT_REL_NEAR(cat.groups[g].vel[1], 2.0, 1e-12);
  }
  // The catalogue: GADGET-4 names, groups by decreasing length, offsets into /IDs.
  const std::string path = protogal_test::fresh_test_dir("fof", "catalogue") + "/fof_tab_000.hdf5";
  write_fof_catalogue(path, s, cat);
  h5::Handle f = h5::open_file(path);
  h5::Handle hd = h5::open_group(f.get(), "Header", path);
  EXPECT_EQ(h5::read_attr_int(hd.get(), "Ngroups_Total", path), 5);
  EXPECT_EQ(h5::read_attr_int(hd.get(), "Nsubgroups_Total", path), 0);
  EXPECT_EQ(h5::read_attr_int(hd.get(), "Nids_Total", path), 1400);
  h5::Handle grp = h5::open_group(f.get(), "Group", path);
  const auto len = h5::read_u64s(grp.get(), "GroupLen", 5, path);
  EXPECT_EQ(len[0], 420u);
  EXPECT_EQ(len[4], 170u);
  const auto off = h5::read_doubles(grp.get(), "GroupOffsetType", 5, 6, path);
  const auto ids = h5::read_u64s(h5::open_group(f.get(), "IDs", path).get(), "ID", 1400, path);
  // Group 1's first dark-matter member in /IDs is one of clump 1's particles.
  const uint64_t first_dm_of_1 = ids[size_t(off[6 * 1 + 1])];
  EXPECT_EQ(dm_clump[first_dm_of_1 - 1000 - gas.size()], 1);
}

TEST(FriendsOfFriends, DensitySelectionNeedsWhatItNames) {
  Snapshot s;
  s.particles.resize(100, 50);
  for (size_t i = 0; i < 100; ++i) {
    s.particles.type[i] = i < 50 ? type_gas : type_dm;
    s.particles.id[i] = i + 1;
    s.particles.mass[i] = 1;
    s.particles.pos[i] = Vec3(double(i % 10), double(i / 10), 0);
    if (i < 50) s.particles.density[i] = i < 20 ? 100.0 : 1.0;
  }
  FofOptions opt;
  opt.primary[type_gas] = true;
  opt.overdensity = 1000;
  EXPECT_THROW(find_groups(s, opt), InputError);  // no cosmology: no mean density
  opt.overdensity = 0;
  opt.density_min = 10;
  opt.linking_length = 1.01;
  opt.min_length = 5;
  const FofCatalogue cat = find_groups(s, opt);
  EXPECT_EQ(cat.linked, 20u);
  ASSERT_EQ(cat.groups.size(), 1u);
  EXPECT_EQ(cat.groups[0].len, 20u);
  opt.primary[type_dm] = true;
  EXPECT_THROW(find_groups(s, opt), InputError);  // DM has no SPH density
  FofOptions b_only;
  b_only.primary[type_dm] = true;
  EXPECT_THROW(find_groups(s, b_only), InputError);  // b needs a mean separation
}

TEST(FriendsOfFriends, DefaultTypesFollowTheFile) {
  // FoF:primary_types auto links dark matter where there is some, else the gas (an SPH run).
  Parameters prm;
  FofOptions::declare(prm);
  prm.resolve();
  const FofOptions opt = FofOptions::from(prm);
  ParticleStore gas_only, both;
  gas_only.resize(10, 10);
  both.resize(10, 4);
  for (size_t i = 0; i < 10; ++i) both.type[i] = i < 4 ? type_gas : type_dm;
  const FofOptions g = opt.for_snapshot(gas_only.counts()), d = opt.for_snapshot(both.counts());
  EXPECT_TRUE(g.primary[type_gas]);
  EXPECT_FALSE(g.primary[type_dm]);
  EXPECT_TRUE(d.primary[type_dm]);
  EXPECT_FALSE(d.primary[type_gas]);
  prm.set_override("FoF:primary_types=0,4");
  prm.resolve();
  const FofOptions explicit_types = FofOptions::from(prm).for_snapshot(both.counts());
  EXPECT_TRUE(explicit_types.primary[type_gas] && explicit_types.primary[4] && !explicit_types.primary[type_dm]);
}
