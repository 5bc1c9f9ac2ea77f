// The Evrard collapse through the bounce (paper Sect. 4.2; docs/physics.md#evrard-collapse): energy and
// momentum conservation, the times of the energy peaks, and individual against constant
// time steps. N = 1000 keeps this a few seconds.
#include <gtest/gtest.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include <filesystem>

#include "csv.hpp"
#include "evrard.hpp"
#include "placement.hpp"
#include "log.hpp"
#include "sim_fixture.hpp"
#include "simulation.hpp"
#include "test_util.hpp"

using namespace protogal;
namespace fs = std::filesystem;

namespace {

/// Writes N-particle Evrard initial conditions (stretched grid) into `dir`; returns the path.
std::string evrard_ics(const fs::path& dir, int n) {
  Parameters ic;
  evrard_declare_params(ic);
  ic.set("Evrard", "N", std::to_string(n));
  ic.resolve();
  const std::string ics = (dir / "ics.hdf5").string();
  write_snapshot(ics, evrard_make(ic), &ic, false);
  return ics;
}

struct Peaks {
  double kin, t_kin, th, t_th, max_dE, max_p;
};

Peaks run_evrard(const std::string& name, bool individual, const std::string& signal_velocity = "pairs") {
  const fs::path dir = protogal_test::fresh_test_dir("evrard", name);
  const std::string ics = evrard_ics(dir, 1000);
  const Parameters p = protogal_test::test_run_params(
      ics, (dir / "out").string(), 1.4,
      {{"Gravity:softening_type0", "0.02"},
       {"TimeIntegration:max_step", individual ? "0.02" : "0.0025"},
       {"TimeIntegration:individual_steps", individual ? "true" : "false"},
       {"Hydro:signal_velocity", signal_velocity}});
  EXPECT_EQ(protogal_test::run_simulation(p), 0);
  const CsvTable t = read_csv((dir / "out" / "energy.csv").string());
  const auto time = t.values("time"), K = t.values("E_kin"), U = t.values("E_th"), E = t.values("E_tot");
  const auto px = t.values("p_x"), py = t.values("p_y"), pz = t.values("p_z");
  Peaks pk{0, 0, 0, 0, 0, 0};
  for (size_t r = 0; r < time.size(); ++r) {
    if (K[r] > pk.kin) { pk.kin = K[r]; pk.t_kin = time[r]; }
    if (U[r] > pk.th) { pk.th = U[r]; pk.t_th = time[r]; }
    pk.max_dE = std::max(pk.max_dE, std::fabs(E[r] / E[0] - 1));
    pk.max_p = std::max(pk.max_p, std::sqrt(px[r] * px[r] + py[r] * py[r] + pz[r] * pz[r]));
  }
  return pk;
}

}  // namespace

TEST(Evrard, CollapseThroughTheBounce) {
  const Peaks pk = run_evrard("individual", true);
  // Measured (Courant 0.3, eta 0.2, theta 0.5): max |dE/E| 2.1e-3; |p| 5e-6 (the tree's forces are not pairwise symmetric;
  // SPH's are); E_kin peaks at 0.234 at t = 0.86, E_th at 1.26 at t = 1.22.
  EXPECT_LT(pk.max_dE, 4e-3);
  EXPECT_LT(pk.max_p, 2e-5);
  // 1-D unsoftened reference (docs/physics.md#evrard-reference): E_kin max 0.450 at t = 0.88, E_th max 1.758
  // at t = 1.07. 3-D SPH peaks lower and, for the thermal energy, later: the shock is spread
  // over ~2h, so the accretion shock converts kinetic energy more slowly. 3-D SPH runs of a
  // few thousand particles are reported to peak in E_th at about 1.2-1.3 near t = 1.1-1.2
  // (recalled, not read from HK89 or SM93: docs/physics.md#evrard-reference), which bounds
  // E_th here; E_kin's peak rises with N towards the 1-D value (0.234 at N = 1000, 0.305 at
  // 4000: pipelines/evrard), so at N = 1000 it lies well below 0.3.
  EXPECT_NEAR(pk.t_kin, 0.88, 0.05);
  EXPECT_GT(pk.t_th, 1.07);
  EXPECT_LT(pk.t_th, 1.30);
  EXPECT_GT(pk.kin, 0.20);
  EXPECT_LT(pk.kin, 0.30);
  EXPECT_GT(pk.th, 1.15);
  EXPECT_LT(pk.th, 1.35);
}

TEST(Evrard, IndividualStepsAgreeWithConstantStep) {
  // The constant step (0.0025) is the smallest individual step; measured differences of
  // the peaks: 0.16% in E_kin, 0.14% in E_th, 0.0025 and 0.01 in their times.
  const Peaks a = run_evrard("individual_vs", true);
  const Peaks b = run_evrard("constant_vs", false);
  for (const auto& [k, v] : {std::pair<const char*, double>{"kin_ind", a.kin}, {"kin_const", b.kin}, {"th_ind", a.th},
                             {"th_const", b.th}, {"tkin_ind", a.t_kin}, {"tkin_const", b.t_kin},
                             {"tth_ind", a.t_th}, {"tth_const", b.t_th}, {"dE_const", b.max_dE}})
    RecordProperty(k, std::to_string(v));
  EXPECT_REL_NEAR(a.kin, b.kin, 0.01);
  EXPECT_REL_NEAR(a.th, b.th, 0.01);
  EXPECT_NEAR(a.t_kin, b.t_kin, 0.02);
  EXPECT_NEAR(a.t_th, b.t_th, 0.03);
  EXPECT_LT(b.max_dE, 5e-4);  // measured 6.6e-5
}

TEST(Evrard, GatherSignalVelocityKeepsTheCollapse) {
  // Hydro:signal_velocity gather (v_sig from i's own kernel only; the galaxy pipeline's
  // choice) must not change the collapse: peaks within 1% of the pairs run, energy as well
  // conserved (at N = 4000 to t = 3: 0.34% against 0.32%, peaks 0.3054 against 0.3055).
  const Peaks a = run_evrard("pairs_vs", true, "pairs");
  const Peaks b = run_evrard("gather_vs", true, "gather");
  EXPECT_REL_NEAR(b.kin, a.kin, 0.01);
  EXPECT_REL_NEAR(b.th, a.th, 0.01);
  EXPECT_NEAR(b.t_kin, a.t_kin, 0.02);
  EXPECT_LT(b.max_dE, 4e-3);
}

TEST(Evrard, StretchedGridIsQuieterThanRandom) {
  // M(<r) = r^2: KS distance of the realised radii, grid against random (docs/physics.md#king-models, #evrard-collapse).
  Parameters p;
  evrard_declare_params(p);
  p.set("Evrard", "N", "4000");
  p.resolve();
  const double ks_grid = ks_distance(evrard_make(p).particles.pos, [](double r) { return std::min(1.0, r * r); });
  p.set("Evrard", "placement", "random");
  p.resolve();
  const double ks_random = ks_distance(evrard_make(p).particles.pos, [](double r) { return std::min(1.0, r * r); });
  EXPECT_LT(ks_grid, 1.0 / 4000);  // exact up to the half-particle offset
  EXPECT_GT(ks_random, 0.3 / std::sqrt(4000.0));
  EXPECT_LT(20 * ks_grid, ks_random);
}

namespace {

/// Two snapshots of the same run hold the same particles to the last bit.
void expect_same_bits(const std::string& path_a, const std::string& path_b) {
  const Snapshot a = read_snapshot(path_a), b = read_snapshot(path_b);
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (size_t i = 0; i < a.particles.size(); ++i) {
    ASSERT_EQ(a.particles.pos[i], b.particles.pos[i]) << "particle " << i;
    ASSERT_EQ(a.particles.vel[i], b.particles.vel[i]) << "particle " << i;
    ASSERT_EQ(a.particles.internal_energy[i], b.particles.internal_energy[i]) << "particle " << i;
    ASSERT_EQ(a.particles.density[i], b.particles.density[i]) << "particle " << i;
    ASSERT_EQ(a.particles.smoothing_length[i], b.particles.smoothing_length[i]) << "particle " << i;
  }
}

}  // namespace

TEST(Evrard, RestartWithGasIsBitIdentical) {
  // Hydrodynamics, individual steps and the limiter's wake-ups all resume exactly.
  const fs::path dir = protogal_test::fresh_test_dir("evrard", "restart");
  const std::string ics = evrard_ics(dir, 1000);
  auto run = [&](const std::string& sub, int stop_after, bool resume) {
    return protogal_test::run_simulation(
        protogal_test::test_run_params(ics, (dir / sub).string(), 1.2,
                                       {{"Gravity:softening_type0", "0.02"},
                                        {"TimeIntegration:max_step", "0.02"},
                                        {"Restart:stop_after_steps", std::to_string(stop_after)},
                                        // a strict limiter, so that it wakes particles up
                                        {"Hydro:max_level_difference", "1"}}),
        resume);
  };
  ASSERT_EQ(run("a", 0, false), 0);
  ASSERT_EQ(run("b", 80, false), 3);  // inside the collapse, between top steps
  ASSERT_EQ(run("b", 0, true), 0);
  expect_same_bits((dir / "a" / "snap_0001.hdf5").string(), (dir / "b" / "snap_0001.hdf5").string());
  const CsvTable ta = read_csv((dir / "a" / "timing.csv").string());
  EXPECT_GT(ta.values("woken")[0], 0.0) << "the limiter never woke a particle: the test does not exercise it";
}

#ifdef _OPENMP
TEST(Evrard, ResultDoesNotDependOnTheThreadCount) {
  // Density, forces, the limiter (reads every wanted bin before raising any) and the kicks
  // each give every particle one fixed summation order, so one thread and three threads
  // must give the same bits, wake-ups included.
  const fs::path dir = protogal_test::fresh_test_dir("evrard", "threads");
  const std::string ics = evrard_ics(dir, 1000);
  const int threads_before = omp_get_max_threads();
  auto run = [&](const std::string& sub, int threads) {
    omp_set_num_threads(threads);
    const int rc = protogal_test::run_simulation(protogal_test::test_run_params(
        ics, (dir / sub).string(), 1.2,
        {{"Gravity:softening_type0", "0.02"}, {"TimeIntegration:max_step", "0.02"}, {"Hydro:max_level_difference", "1"}}));
    omp_set_num_threads(threads_before);
    return rc;
  };
  ASSERT_EQ(run("one", 1), 0);
  ASSERT_EQ(run("three", 3), 0);
  expect_same_bits((dir / "one" / "snap_0001.hdf5").string(), (dir / "three" / "snap_0001.hdf5").string());
  const CsvTable t1 = read_csv((dir / "one" / "timing.csv").string());
  const CsvTable t3 = read_csv((dir / "three" / "timing.csv").string());
  EXPECT_EQ(t1.values("steps")[0], t3.values("steps")[0]);
  EXPECT_EQ(t1.values("woken")[0], t3.values("woken")[0]);
  EXPECT_GT(t1.values("woken")[0], 0.0) << "the limiter never woke a particle: the test does not exercise it";
}
#endif
