// The collectives of core/processes and the decomposition of core/domain, on however many
// processes mpirun started (mpi_unit.sh: alone, then 2, 3 and 4 processes). Every
// process draws the same global particle set and keeps its own slice, so each check can be
// compared with what one process computes from the whole set.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include <filesystem>

#include "domain.hpp"
#include "hdf5_pieces.hpp"
#include "processes.hpp"

using namespace protogal;

const ProcessGroup* group = nullptr;  // the processes of this test run (set by main)

namespace {

/// The same N clustered points on every process (half in three tight clumps).
std::vector<Vec3> global_points(size_t n, unsigned seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, 0.01);
  const Vec3 c[3] = {{0.2, 0.3, 0.4}, {0.8, 0.1, 0.5}, {0.5, 0.9, 0.05}};
  std::vector<Vec3> p(n);
  for (size_t i = 0; i < n; ++i) {
    if (i % 2) p[i] = Vec3(u(gen), u(gen), u(gen));
    else p[i] = c[i % 3] + Vec3(g(gen), g(gen), g(gen));
  }
  return p;
}

/// This process's slice of [0, n): contiguous, or every R-th when `strided`.
std::vector<size_t> my_slice(size_t n, bool strided) {
  const size_t R = size_t(group->size()), r = size_t(group->rank());
  std::vector<size_t> out;
  for (size_t i = 0; i < n; ++i)
    if (strided ? i % R == r : i * R / n == r) out.push_back(i);
  return out;
}

}  // namespace

TEST(Processes, OnOneNodeTheNetworkPmlIsLeftOutUnlessTheUserChose) {
  std::map<std::string, std::string> env;
  auto lookup = [&](const char* name) -> const char* {
    const auto it = env.find(name);
    return it == env.end() ? nullptr : it->second.c_str();
  };
  EXPECT_EQ(pml_for_one_node(lookup), "");  // not started by OpenMPI's launcher
  env = {{"OMPI_COMM_WORLD_SIZE", "4"}, {"OMPI_COMM_WORLD_LOCAL_SIZE", "4"}};
  EXPECT_EQ(pml_for_one_node(lookup), "^cm");
  env["OMPI_COMM_WORLD_LOCAL_SIZE"] = "2";  // two nodes
  EXPECT_EQ(pml_for_one_node(lookup), "");
  env["OMPI_COMM_WORLD_LOCAL_SIZE"] = "4";
  env["OMPI_MCA_mtl"] = "psm2";
  EXPECT_EQ(pml_for_one_node(lookup), "");
  env.erase("OMPI_MCA_mtl");
  env["OMPI_MCA_pml"] = "ucx";
  EXPECT_EQ(pml_for_one_node(lookup), "");
}

TEST(Processes, ThisRunsPmlIsTheOneExpected) {
  // mpi_unit.sh says what this run should have: "^cm" under a plain mpirun on this machine,
  // the user's choice where it passed one, none when started alone.
  const char* expected = std::getenv("EXPECTED_OMPI_MCA_PML");
  if (!expected) GTEST_SKIP() << "EXPECTED_OMPI_MCA_PML not set";
  const char* pml = std::getenv("OMPI_MCA_pml");
  EXPECT_EQ(std::string(pml ? pml : ""), std::string(expected));
}

TEST(Processes, InRankOrderHasTheBitsOfOneLoop) {
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> x(1001);
  for (double& v : x) v = std::exp(10 * u(gen));  // a wide range, so that order matters
  double serial = 0;
  for (double v : x) serial += v;
  const double parallel = group->in_rank_order(0.0, [&](double s) {
    for (size_t i : my_slice(x.size(), false)) s += x[i];
    return s;
  });
  EXPECT_EQ(parallel, serial);
}

TEST(Processes, SumInRankOrderAddsEachProcessInTurn) {
  // Each process's vector of numbers of widely different sizes: the sums must be those of
  // ((v_0 + v_1) + v_2) + ..., formed here from every process's vector, bit for bit.
  std::mt19937_64 gen(11 + uint64_t(group->rank()));
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> mine(777);
  for (double& v : mine) v = std::exp(10 * u(gen));
  const std::vector<double> every = group->all_gather(mine);
  std::vector<double> serial(mine.size(), 0.0);
  for (size_t r = 0; r < size_t(group->size()); ++r)
    for (size_t k = 0; k < mine.size(); ++k) serial[k] = r == 0 ? every[k] : serial[k] + every[r * mine.size() + k];
  std::vector<double> summed = mine;
  group->sum_in_rank_order(summed);
  EXPECT_EQ(summed, serial);
}

TEST(Processes, AllToAllDeliversEveryItemToItsDestination) {
  const int R = group->size(), me = group->rank();
  std::vector<std::vector<uint64_t>> send(static_cast<size_t>(R));
  for (int r = 0; r < R; ++r)
    for (int k = 0; k <= r + me; ++k) send[size_t(r)].push_back(uint64_t(1000 * me + 10 * r + k));
  std::vector<size_t> from;
  const std::vector<uint64_t> got = group->all_to_all(send, &from);
  size_t at = 0;
  for (int s = 0; s < R; ++s) {
    ASSERT_EQ(from[size_t(s)], size_t(me + s + 1)) << "from " << s;
    for (int k = 0; k <= me + s; ++k) EXPECT_EQ(got[at++], uint64_t(1000 * s + 10 * me + k));
  }
  EXPECT_EQ(at, got.size());
  EXPECT_EQ(group->sum(uint64_t(me + 1)), uint64_t(R * (R + 1) / 2));
  const std::vector<int> everyone = group->all_gather(std::vector<int>(size_t(me + 1), me));
  EXPECT_EQ(everyone.size(), size_t(R * (R + 1) / 2));
  EXPECT_TRUE(std::is_sorted(everyone.begin(), everyone.end()));
  const std::vector<int> at_root = group->gather(std::vector<int>{me});
  EXPECT_EQ(at_root.size(), group->is_root() ? size_t(R) : 0u);
}

TEST(Processes, PiecesReachRank0InRankOrderAndFillOneDataset) {
  // Pieces of different sizes, rank 1's empty: rank 0 must see each process once, in rank
  // order, and the dataset must hold their rows one after another.
  const int R = group->size(), me = group->rank();
  const size_t rows = me == 1 ? 0 : size_t(me + 2);
  std::vector<double> mine(3 * rows);
  for (size_t k = 0; k < mine.size(); ++k) mine[k] = 1000.0 * me + double(k);
  std::vector<int> seen;
  std::vector<size_t> sizes;
  group->to_root_in_turn(mine.data(), mine.size(), [&](int rank, const double* items, size_t n) {
    seen.push_back(rank);
    sizes.push_back(n);
    if (n > 0) {
      EXPECT_EQ(items[n - 1], 1000.0 * rank + double(n - 1)) << "from " << rank;
    }
  });
  std::vector<int> ranks(group->is_root() ? size_t(R) : 0u);
  std::iota(ranks.begin(), ranks.end(), 0);
  EXPECT_EQ(seen, ranks);
  for (size_t r = 0; r < sizes.size(); ++r) EXPECT_EQ(sizes[r], r == 1 ? 0u : 3 * (r + 2));

  const std::vector<double> every = group->all_gather(mine);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("protogal_pieces_" + std::to_string(getpid()) + ".hdf5")).string();
  h5::Handle file;
  if (group->is_root()) file = h5::create_file(path);
  h5::write_dataset_in_pieces(group->is_root() ? file.get() : -1, "pos", mine.data(), rows, 3, *group);
  if (!group->is_root()) return;
  h5::finish_file(file);
  h5::Handle f = h5::open_file(path);
  EXPECT_EQ(h5::read_doubles(f.get(), "pos", every.size() / 3, 3, path), every);
  std::filesystem::remove(path);
}

TEST(Domain, EqualSharesWhicheverProcessReadWhichParticle) {
  // 20000 points, half in clumps: each process's share of the weight is W/R to within the
  // weight of one key, and the cuts are the same when the particles start out dealt
  // differently among the processes.
  const size_t n = 20000;
  const auto pos = global_points(n, 7);
  std::vector<uint64_t> weight(n);
  for (size_t i = 0; i < n; ++i) weight[i] = 1 + i % 5;  // measured work, in whole units
  const uint64_t total = std::accumulate(weight.begin(), weight.end(), uint64_t(0));
  std::vector<uint64_t> firsts[2];
  for (int strided = 0; strided < 2; ++strided) {
    std::vector<Vec3> mine;
    std::vector<uint64_t> w;
    for (size_t i : my_slice(n, strided)) {
      mine.push_back(pos[i]);
      w.push_back(weight[i]);
    }
    const KeyCube cube = KeyCube::around(mine, 0, *group);
    std::vector<uint64_t> keys;
    for (const Vec3& x : mine) keys.push_back(cube.key(x));
    const Domain d = Domain::balanced(cube, keys, w, *group);
    for (int r = 0; r <= group->size(); ++r) firsts[strided].push_back(d.first_key(r));
    // Each process's owned weight, counted over the whole set.
    std::vector<uint64_t> owned(size_t(group->size()), 0);
    for (size_t i = 0; i < n; ++i) owned[size_t(d.owner(cube.key(pos[i])))] += weight[i];
    for (int r = 0; r < group->size(); ++r)
      EXPECT_NEAR(double(owned[size_t(r)]), double(total) / group->size(), 5.0) << "process " << r;
  }
  EXPECT_EQ(firsts[0], firsts[1]);
}

TEST(Domain, ACutKeptForACheckpointOwnsAsTheCutAndABrokenOneIsRefused) {
  // The simulator keeps its cut (and writes it into checkpoints) in a doubled cube, where
  // every particle of the cut lies within the middle half of each side.
  const size_t n = 4000;
  const auto pos = global_points(n, 11);
  std::vector<Vec3> mine;
  for (size_t i : my_slice(n, false)) mine.push_back(pos[i]);
  const KeyCube tight = KeyCube::around(mine, 0, *group), cube = tight.doubled();
  for (int d = 0; d < 3; ++d) {
    EXPECT_EQ(cube.centre[d], tight.centre[d]);
    EXPECT_LE(cube.lo[d], tight.lo[d] - 0.5 * tight.side * (1 - 1e-12));
  }
  EXPECT_EQ(cube.side, 2 * tight.side);
  std::vector<uint64_t> keys;
  for (const Vec3& x : mine) keys.push_back(cube.key(x));
  const Domain cut = Domain::balanced(cube, keys, std::vector<uint64_t>(keys.size(), 1), *group);
  const Domain kept = Domain::with_cuts(cut.cube(), cut.starts());
  for (const Vec3& x : pos) EXPECT_EQ(kept.owner(kept.cube().key(x)), cut.owner(cube.key(x)));
  const uint64_t end = uint64_t(1) << (3 * KeyCube::bits);
  EXPECT_THROW(Domain::with_cuts(cube, {1, end}), std::invalid_argument);        // not from 0
  EXPECT_THROW(Domain::with_cuts(cube, {0, end - 1}), std::invalid_argument);    // not to the end
  EXPECT_THROW(Domain::with_cuts(cube, {0, 9, 5, end}), std::invalid_argument);  // falling
  EXPECT_THROW(Domain::with_cuts(cube, {0}), std::invalid_argument);
}

TEST(Domain, SentParticlesArriveAtTheirOwnersAndMergeInOrder) {
  const size_t n = 5000;
  const auto pos = global_points(n, 9);
  std::vector<uint64_t> index = [&] {
    std::vector<uint64_t> v;
    for (size_t i : my_slice(n, false)) v.push_back(i);
    return v;
  }();
  std::vector<Vec3> mine;
  for (uint64_t i : index) mine.push_back(pos[i]);
  const KeyCube cube = KeyCube::around(mine, 1.0, *group);
  std::vector<uint64_t> keys;
  for (const Vec3& x : mine) keys.push_back(cube.key(x));
  const Domain d = Domain::balanced(cube, keys, std::vector<uint64_t>(keys.size(), 1), *group);
  std::vector<int> dest;
  for (uint64_t k : keys) dest.push_back(d.owner(k));
  std::vector<size_t> from;
  std::vector<uint64_t> got = send_to_owners(index, dest, *group, &from);
  merge_runs(got, from, std::less<uint64_t>());
  EXPECT_TRUE(std::is_sorted(got.begin(), got.end()));
  for (uint64_t i : got) EXPECT_EQ(d.owner(cube.key(pos[i])), group->rank());
  EXPECT_EQ(group->sum(uint64_t(got.size())), n);
}

TEST(Domain, AStoreAlongTheCurveIsInTypeThenKeyOrderEachParticleWithAllItsFields) {
  // Each process's slice of 3000 clustered points, a third of them gas (first, as in every
  // store), each field a function of the particle's index in the whole set.
  const size_t n = 3000;
  const auto pos = global_points(n, 11);
  std::vector<size_t> gas, dm;
  for (size_t i : my_slice(n, true)) (i % 3 == 0 ? gas : dm).push_back(i);
  ParticleStore p;
  p.resize(gas.size() + dm.size(), gas.size());
  size_t k = 0;
  for (const auto* list : {&gas, &dm})
    for (size_t i : *list) {
      p.type[k] = list == &gas ? type_gas : type_dm;
      p.softening_class[k] = p.type[k];
      p.id[k] = i + 1;
      p.mass[k] = 1.0 + double(i);
      p.pos[k] = pos[i];
      p.vel[k] = 2 * pos[i];
      p.acc[k] = 3 * pos[i];
      p.pot[k] = -double(i);
      p.time_bin[k] = int8_t(i % 7);
      if (list == &gas)
        for (auto* a : p.gas_arrays()) (*a)[k] = 0.5 * double(i);
      ++k;
    }
  sort_along_curve(p, *group);
  p.check_consistent();
  const KeyCube cube = KeyCube::around(p.pos, 0, *group).doubled();
  size_t out_of_order = 0, changed = 0;
  for (size_t j = 0; j < p.size(); ++j) {
    const size_t i = p.id[j] - 1;
    changed += p.mass[j] != 1.0 + double(i) || p.pos[j] != pos[i] || p.vel[j] != 2 * pos[i] ||
               p.acc[j] != 3 * pos[i] || p.pot[j] != -double(i) || p.time_bin[j] != int8_t(i % 7) ||
               p.softening_class[j] != p.type[j] || (p.type[j] == type_gas) != (i % 3 == 0);
    if (p.type[j] == type_gas)
      for (auto* a : p.gas_arrays()) changed += (*a)[j] != 0.5 * double(i);
    // Type, then key, then the place before (here the index in the whole set).
    if (j > 0) {
      const uint64_t ka = cube.key(p.pos[j - 1]), kb = cube.key(p.pos[j]);
      out_of_order += p.type[j - 1] != p.type[j] ? p.type[j - 1] > p.type[j]
                                                  : ka != kb ? ka > kb : p.id[j - 1] > p.id[j];
    }
  }
  EXPECT_EQ(changed, 0u);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(p.size(), gas.size() + dm.size());
  EXPECT_THROW(p.permute(std::vector<uint32_t>(p.size() + 1)), std::logic_error);
  if (!gas.empty() && !dm.empty()) {  // a dark-matter particle into the gas's places
    std::vector<uint32_t> swapped(p.size());
    std::iota(swapped.begin(), swapped.end(), 0u);
    std::swap(swapped[0], swapped.back());
    EXPECT_THROW(p.permute(swapped), std::logic_error);
  }
}

int main(int argc, char** argv) {
  ProcessGroup processes(argc, argv);
  group = &processes;
  ::testing::InitGoogleTest(&argc, argv);
  if (processes.rank() != 0) {  // one process reports; every one's failures set the status
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  const int failed = RUN_ALL_TESTS();
  return int(processes.sum(uint64_t(failed != 0)) > 0);
}
