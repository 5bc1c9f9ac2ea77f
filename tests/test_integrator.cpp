// The block-step leapfrog: energy conservation on a King model, outputs exactly at the
// requested times, the constant-step option, and bit-identical restarts.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "csv.hpp"
#include "king.hpp"
#include "log.hpp"
#include "sim_fixture.hpp"
#include "simulation.hpp"
#include "test_util.hpp"

using namespace protogal;
namespace fs = std::filesystem;

namespace {

std::string fresh_dir(const std::string& name) { return protogal_test::fresh_test_dir("integrator", name); }

std::string king_ics(const std::string& dir, size_t n) {
  Parameters prm;
  king_declare_params(prm);
  prm.set("King", "N", std::to_string(n));
  prm.resolve();
  const std::string path = dir + "/ics.hdf5";
  write_snapshot(path, king_make(prm), &prm, false);
  return path;
}

/// Simulation parameters for a short King run into `dir`, plus `settings`.
Parameters sim_params(const std::string& dir, const std::string& ics, double t_end,
                      std::vector<std::pair<std::string, std::string>> settings = {}) {
  settings.insert(settings.begin(), {{"Gravity:softening_type1", "0.02"},
                                     {"Gravity:theta", "0.7"},
                                     {"TimeIntegration:max_step", "0.05"}});
  return protogal_test::test_run_params(ics, dir + "/out", t_end, settings);
}

}  // namespace

TEST(Integrator, KingEnergyConservationAndExactOutputTimes) {
  const std::string dir = fresh_dir("energy");
  const std::string ics = king_ics(dir, 2000);
  std::ofstream(dir + "/outputs.txt") << "# extra output\n0.3\n2.5\n";
  ASSERT_EQ(protogal_test::run_simulation(sim_params(
                dir, ics, 1.0, {{"Output:delta_time", "0.25"}, {"Output:output_list", dir + "/outputs.txt"}})),
            0);
  // Outputs: 0, 0.25, 0.3, 0.5, 0.75, 1.0 (2.5 lies beyond the end and is ignored).
  const double expected[] = {0, 0.25, 0.3, 0.5, 0.75, 1.0};
  for (int k = 0; k < 6; ++k) {
    const Snapshot s = read_snapshot(log::format("%s/out/snap_%04d.hdf5", dir.c_str(), k));
    EXPECT_EQ(s.header.time, expected[k]) << "snapshot " << k;
  }
  EXPECT_FALSE(fs::exists(dir + "/out/snap_0006.hdf5"));
  const CsvTable stats = read_csv(dir + "/out/energy.csv");
  const auto E = stats.values("E_tot");
  const auto levels = stats.values("levels");
  double worst = 0;
  for (double e : E) worst = std::max(worst, std::fabs(e / E[0] - 1));
  // Measured 2.2e-4 for this set-up (eta 0.2, theta 0.7, eps 0.02, 2000 particles, 1 time unit).
  EXPECT_LT(worst, 5e-4);
  EXPECT_GT(*std::max_element(levels.begin(), levels.end()), 1.0);  // individual steps in use
  EXPECT_REL_NEAR(stats.values("time").back(), 1.0, 1e-15);
}

TEST(Integrator, AnOutputListedAtTheEndIsTheFinalSnapshotWithoutAWarning) {
  // A list that names the end (z = 0 of a run to a = 1) writes it once, silently; a time
  // beyond the end is still reported.
  const std::string dir = fresh_dir("end_in_list");
  const std::string ics = king_ics(dir, 300);
  std::ofstream(dir + "/outputs.txt") << "0.2\n0.5\n";
  std::ofstream(dir + "/outputs_beyond.txt") << "0.2\n0.7\n";
  auto run = [&](const std::string& list, const std::string& out) {
    testing::internal::CaptureStderr();
    const int rc = protogal_test::run_simulation(sim_params(
        dir + "/" + out, ics, 0.5, {{"TimeIntegration:max_step", "0.05"}, {"Output:output_list", dir + "/" + list}}));
    EXPECT_EQ(rc, 0);
    return testing::internal::GetCapturedStderr();
  };
  EXPECT_EQ(run("outputs.txt", "a"), "");
  EXPECT_EQ(read_snapshot(dir + "/a/out/snap_0002.hdf5").header.time, 0.5);
  EXPECT_FALSE(fs::exists(dir + "/a/out/snap_0003.hdf5"));
  EXPECT_NE(run("outputs_beyond.txt", "b").find("output time 0.7"), std::string::npos);
}

TEST(Integrator, ConservationGuardWarnsOnceAndStopsPastItsLimit) {
  // A King model on a coarse constant step drifts in energy by ~1e-3 over the run: past
  // Statistics:energy_warning it warns once, past Statistics:energy_limit it stops (status 4).
  const std::string dir = fresh_dir("guard");
  const std::string ics = king_ics(dir, 300);
  auto run = [&](const std::string& out, std::vector<std::pair<std::string, std::string>> guard, int& rc) {
    guard.insert(guard.begin(), {{"TimeIntegration:individual_steps", "false"}, {"TimeIntegration:max_step", "0.05"}});
    testing::internal::CaptureStderr();
    rc = protogal_test::run_simulation(sim_params(dir + "/" + out, ics, 1.0, guard));
    return testing::internal::GetCapturedStderr();
  };
  int rc = -1;
  const std::string warned = run("warn", {{"Statistics:energy_warning", "1e-6"}}, rc);
  EXPECT_EQ(rc, 0);
  size_t count = 0;
  for (size_t at = warned.find("exceeds Statistics:energy_warning"); at != std::string::npos;
       at = warned.find("exceeds Statistics:energy_warning", at + 1))
    ++count;
  EXPECT_EQ(count, 1u) << warned;
  const std::string stopped = run("stop", {{"Statistics:energy_limit", "1e-6"}}, rc);
  EXPECT_EQ(rc, 4);
  EXPECT_NE(stopped.find("exceeds Statistics:energy_limit"), std::string::npos) << stopped;
  EXPECT_FALSE(fs::exists(dir + "/stop/out/snap_0001.hdf5"));  // stopped before the end
  // The defaults (5% in energy, 1% in momentum) let this run through silently.
  EXPECT_EQ(run("quiet", {}, rc), "");
  EXPECT_EQ(rc, 0);
}

TEST(Integrator, StopFileAndCheckpointSignal) {
  // A file STOP in the output folder: checkpoint, stop (status 3), the file removed; the
  // resumed run ends where an uninterrupted one does. SIGUSR1 (its flag here): a checkpoint
  // after the step, and the run goes on.
  const std::string dir = fresh_dir("stop_file");
  const std::string ics = king_ics(dir, 400);
  ASSERT_EQ(protogal_test::run_simulation(sim_params(dir + "/a", ics, 0.5)), 0);
  fs::create_directories(dir + "/b/out");
  std::ofstream(dir + "/b/out/STOP") << "";
  ASSERT_EQ(protogal_test::run_simulation(sim_params(dir + "/b", ics, 0.5)), 3);
  EXPECT_FALSE(fs::exists(dir + "/b/out/STOP"));
  EXPECT_TRUE(fs::exists(dir + "/b/out/restart/restart.hdf5"));
  ASSERT_EQ(protogal_test::run_simulation(sim_params(dir + "/b", ics, 0.5), true), 0);
  const Snapshot a = read_snapshot(dir + "/a/out/snap_0001.hdf5"), b = read_snapshot(dir + "/b/out/snap_0001.hdf5");
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (size_t i = 0; i < a.particles.size(); ++i) ASSERT_EQ(a.particles.pos[i], b.particles.pos[i]) << i;
  g_checkpoint_signal.store(1);
  ASSERT_EQ(protogal_test::run_simulation(sim_params(dir + "/c", ics, 0.5)), 0);
  EXPECT_EQ(g_checkpoint_signal.load(), 0);
  EXPECT_TRUE(fs::exists(dir + "/c/out/restart/restart.hdf5"));
  EXPECT_TRUE(fs::exists(dir + "/c/out/snap_0001.hdf5"));
}

TEST(Integrator, NumericalFaultStopsWithACrashSnapshot) {
  // A step below TimeIntegration:min_step is a fault: status 5, the particle and the field
  // named, and crash.hdf5 with the state, which the snapshot reader opens.
  const std::string dir = fresh_dir("fault");
  const std::string ics = king_ics(dir, 300);
  testing::internal::CaptureStderr();
  const int rc = protogal_test::run_simulation(sim_params(dir, ics, 0.5, {{"TimeIntegration:min_step", "0.04"}}));
  const std::string msg = testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 5);
  EXPECT_NE(msg.find("particle ID"), std::string::npos) << msg;
  EXPECT_NE(msg.find("time step (below TimeIntegration:min_step)"), std::string::npos) << msg;
  const Snapshot crash = read_snapshot(dir + "/out/crash.hdf5");
  EXPECT_EQ(crash.particles.size(), 300u);
  EXPECT_GT(crash.header.time, 0.0);
  EXPECT_LT(crash.header.time, 0.5);
}

TEST(Integrator, ConstantStepOccupiesOneLevel) {
  const std::string dir = fresh_dir("constant");
  ASSERT_EQ(protogal_test::run_simulation(sim_params(
                dir, king_ics(dir, 500), 0.3,
                {{"TimeIntegration:individual_steps", "false"}, {"TimeIntegration:max_step", "0.01"}})),
            0);
  const CsvTable stats = read_csv(dir + "/out/energy.csv");
  for (double l : stats.values("levels")) EXPECT_EQ(l, 1.0);
  for (double dt : stats.values("dt_min")) EXPECT_REL_NEAR(dt, 0.01, 1e-12);
  EXPECT_EQ(stats.rows.size(), 31u);  // a row per step, plus the initial one
}

TEST(Integrator, RestartIsBitIdentical) {
  const std::string dir = fresh_dir("restart");
  const std::string ics = king_ics(dir, 1000);
  auto final_snapshot = [](const std::string& d) { return read_snapshot(d + "/out/snap_0002.hdf5"); };
  // Runs into `sub`; stop_after_steps 0 means "to the end". Returns the exit status.
  auto run = [&](const std::string& sub, int stop_after_steps, bool resume) {
    return protogal_test::run_simulation(
        sim_params(dir + "/" + sub, ics, 0.4,
                   {{"Output:delta_time", "0.2"}, {"Restart:stop_after_steps", std::to_string(stop_after_steps)}}),
        resume);
  };
  ASSERT_EQ(run("a", 0, false), 0);
  ASSERT_EQ(run("b", 23, false), 3);  // stops mid-way through a top step, between outputs
  ASSERT_EQ(run("b", 0, true), 0);
  const Snapshot a = final_snapshot(dir + "/a"), b = final_snapshot(dir + "/b");
  ASSERT_EQ(a.particles.size(), b.particles.size());
  EXPECT_EQ(a.header.time, b.header.time);
  for (size_t i = 0; i < a.particles.size(); ++i) {
    ASSERT_EQ(a.particles.pos[i], b.particles.pos[i]) << "particle " << i;
    ASSERT_EQ(a.particles.vel[i], b.particles.vel[i]) << "particle " << i;
    ASSERT_EQ(a.particles.pot[i], b.particles.pot[i]) << "particle " << i;
  }
  // The statistics file continues exactly, apart from the wall-clock column.
  const CsvTable sa = read_csv(dir + "/a/out/energy.csv"), sb = read_csv(dir + "/b/out/energy.csv");
  ASSERT_EQ(sa.rows.size(), sb.rows.size());
  const size_t wall = sa.column("wall_s");
  for (size_t r = 0; r < sa.rows.size(); ++r)
    for (size_t c = 0; c < sa.columns.size(); ++c)
      if (c != wall) {
        ASSERT_EQ(sa.rows[r][c], sb.rows[r][c]) << "row " << r << " column " << sa.columns[c];
      }
}
