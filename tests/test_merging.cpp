// Gas-particle merging: exact conservation in one merge, and merging during a cold collapse
// (mass conserved to rounding, particle number falling, a complete merge log, bit-identical
// restarts).
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "csv.hpp"
#include "evrard.hpp"
#include "log.hpp"
#include "merging/merging.hpp"
#include "sim_fixture.hpp"
#include "simulation.hpp"
#include "test_util.hpp"

using namespace protogal;
namespace fs = std::filesystem;

TEST(Merging, PairConservesMassMomentumCentreOfMassAndEnergy) {
  for (bool heat : {true, false}) {
    ParticleStore p;
    p.resize(2, 2);
    p.type = {type_gas, type_gas};
    p.id = {7, 9};
    p.mass = {0.3, 0.7};
    p.pos = {Vec3(0.1, 0.2, -0.3), Vec3(-0.2, 0.05, 0.4)};
    p.vel = {Vec3(1.0, -2.0, 0.5), Vec3(-0.4, 0.3, 2.0)};
    p.internal_energy = {0.8, 0.2};
    p.smoothing_length = {0.01, 0.02};
    const double M = 1.0;
    const Vec3 P = 0.3 * p.vel[0] + 0.7 * p.vel[1], X = 0.3 * p.pos[0] + 0.7 * p.pos[1];
    const double KU = 0.5 * 0.3 * p.vel[0].squaredNorm() + 0.5 * 0.7 * p.vel[1].squaredNorm() + 0.3 * 0.8 + 0.7 * 0.2;
    const Vec3 L = 0.3 * p.pos[0].cross(p.vel[0]) + 0.7 * p.pos[1].cross(p.vel[1]);
    const MergeRecord r = merge_pair(p, 1, 0, heat);
    EXPECT_EQ(r.survivor, 9u);
    EXPECT_EQ(r.absorbed, 7u);
    EXPECT_DOUBLE_EQ(p.mass[1], M);
    EXPECT_LT((p.mass[1] * p.vel[1] - P).norm(), 1e-15);
    EXPECT_LT((p.pos[1] - X).norm(), 1e-15);
    const double KU_after = 0.5 * p.mass[1] * p.vel[1].squaredNorm() + p.mass[1] * p.internal_energy[1];
    EXPECT_NEAR(KU_after, KU - (heat ? 0.0 : r.kinetic_to_heat), 1e-15);
    EXPECT_GT(r.kinetic_to_heat, 0);
    // The angular momentum lost is the pair's spin about its centre of mass.
    const Vec3 L_after = p.mass[1] * p.pos[1].cross(p.vel[1]);
    EXPECT_NEAR((L - L_after).norm(), r.spin_lost, 1e-15);
  }
}

TEST(Merging, PairAcrossAPeriodicFaceMergesAtItsNearestImages) {
  // Two particles 0.02 apart through the x = 0 face of a box of side 1: the merged particle
  // sits at the mass-weighted nearest-image centre, inside the box, with the relative
  // velocity of the nearest-image pair (the Hubble flow of a comoving frame included).
  ParticleStore p;
  p.resize(2, 2);
  p.type = {type_gas, type_gas};
  p.id = {1, 2};
  p.mass = {0.25, 0.75};
  p.pos = {Vec3(0.995, 0.5, 0.5), Vec3(0.005, 0.5, 0.5)};
  p.vel = {Vec3(0, 0, 0), Vec3(0, 0, 0)};
  p.internal_energy = {1.0, 1.0};
  p.smoothing_length = {0.01, 0.01};
  Frame comoving;
  comoving.comoving = true;
  comoving.a = 0.5;
  comoving.hubble = 3.0;
  const MergeRecord r = merge_pair(p, 1, 0, true, comoving, 1.0);
  // Nearest images: x_0 = -0.005, x_1 = 0.005; centre 0.25 (-0.005) + 0.75 (0.005) = 0.0025.
  EXPECT_NEAR(p.pos[1][0], 0.0025, 1e-15);
  EXPECT_GE(p.pos[1][0], 0.0);
  EXPECT_LT(p.pos[1][0], 1.0);
  // Relative kinetic energy from the Hubble flow alone: dv = a H (x_1 - x_0) = 1.5 * 0.01.
  const double dv = comoving.a * comoving.hubble * 0.01;
  EXPECT_NEAR(r.kinetic_to_heat, 0.5 * 0.25 * 0.75 / 1.0 * dv * dv, 1e-15);
  // The same pair near the far face ends inside the box too.
  p.resize(2, 2);
  p.mass = {0.75, 0.25};
  p.pos = {Vec3(0.999, 0.5, 0.5), Vec3(0.011, 0.5, 0.5)};
  merge_pair(p, 0, 1, true, comoving, 1.0);
  EXPECT_NEAR(p.pos[0][0], 0.002, 1e-12);  // 0.75 * 0.999 + 0.25 * 1.011 = 1.002, wrapped
}

namespace {

/// A cold Evrard sphere (u0 = 0.005) that collapses to a dense core where h drops below
/// twice the gas softening, with merging on. Returns the output folder.
std::string cold_collapse(const std::string& name, int stop_after, bool resume, bool make_ics = true) {
  const auto dir = fs::temp_directory_path() / "protogal_test_merging" / name;
  const std::string ics = (dir.parent_path() / "ics.hdf5").string();
  if (make_ics) {
    fs::create_directories(dir.parent_path());
    Parameters ic;
    evrard_declare_params(ic);
    ic.set("Evrard", "N", "1000");
    ic.set("Evrard", "u0", "0.005");
    ic.resolve();
    write_snapshot(ics, evrard_make(ic), &ic, false);
  }
  if (!resume) fs::remove_all(dir);
  const Parameters p = protogal_test::test_run_params(ics, (dir / "out").string(), 1.1,
                                                      {{"Gravity:softening_type0", "0.02"},
                                                       {"TimeIntegration:max_step", "0.02"},
                                                       {"Restart:stop_after_steps", std::to_string(stop_after)},
                                                       {"Merging:enabled", "true"},
                                                       {"Merging:h_over_softening", "2"}});
  EXPECT_EQ(protogal_test::run_simulation(p, resume), stop_after > 0 ? 3 : 0);
  return (dir / "out").string();
}

}  // namespace

TEST(Merging, ColdCollapseMergesAndConserves) {
  const std::string out = cold_collapse("full", 0, false);
  const CsvTable stats = read_csv(out + "/energy.csv");
  const auto ngas = stats.values("N_gas");
  for (size_t r = 1; r < ngas.size(); ++r) EXPECT_LE(ngas[r], ngas[r - 1]) << "row " << r;
  EXPECT_LT(ngas.back(), 950.0) << "no merging happened: the test is blind";
  const Snapshot first = read_snapshot(out + "/snap_0000.hdf5"), last = read_snapshot(out + "/snap_0001.hdf5");
  EXPECT_REL_NEAR(last.particles.total_mass(), first.particles.total_mass(), 1e-13);
  const auto px = stats.values("p_x"), py = stats.values("p_y"), pz = stats.values("p_z");
  EXPECT_LT(std::sqrt(px.back() * px.back() + py.back() * py.back() + pz.back() * pz.back()), 1e-4);
  // The merge log accounts for every particle that disappeared, and only for those.
  const CsvTable log_table = read_csv(out + "/merges.csv");
  EXPECT_EQ(double(log_table.rows.size()), ngas.front() - ngas.back());
  std::set<uint64_t> ids(last.particles.id.begin(), last.particles.id.end());
  for (double a : log_table.values("absorbed_id")) EXPECT_EQ(ids.count(uint64_t(a)), 0u);
  double max_mass = 0;
  for (double m : last.particles.mass) max_mass = std::max(max_mass, m);
  EXPECT_LE(max_mass, 4 * 1e-3 * (1 + 1e-12));  // the mass ceiling (4 x the initial mass)
}

TEST(Merging, RestartWithMergingIsBitIdentical) {
  const std::string a = cold_collapse("a", 0, false);
  cold_collapse("b", 120, false, false);  // stops mid-way through the merging phase (t ~ 0.9)
  const std::string b = cold_collapse("b", 0, true, false);
  const Snapshot sa = read_snapshot(a + "/snap_0001.hdf5"), sb = read_snapshot(b + "/snap_0001.hdf5");
  ASSERT_EQ(sa.particles.size(), sb.particles.size());
  for (size_t i = 0; i < sa.particles.size(); ++i) {
    ASSERT_EQ(sa.particles.id[i], sb.particles.id[i]);
    ASSERT_EQ(sa.particles.pos[i], sb.particles.pos[i]) << "particle " << i;
    ASSERT_EQ(sa.particles.internal_energy[i], sb.particles.internal_energy[i]) << "particle " << i;
  }
  EXPECT_EQ(read_csv(a + "/merges.csv").rows.size(), read_csv(b + "/merges.csv").rows.size());
}
