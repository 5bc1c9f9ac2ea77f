// Energy-diffusion statistics and conservation maxima on constructed inputs with known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "energy.hpp"
#include "test_util.hpp"

using namespace protogal;

namespace {

Snapshot snapshot_with_energies(const std::vector<double>& e, double time) {
  Snapshot s;
  s.particles.resize(e.size(), 0);
  for (size_t i = 0; i < e.size(); ++i) {
    s.particles.type[i] = type_dm;
  }
  for (size_t i = 0; i < e.size(); ++i) {
    s.particles.id[i] = i + 1;
    s.particles.pot[i] = e[i] - 0.5;  // v^2/2 = 0.5 below
    s.particles.vel[i] = Vec3(1, 0, 0);
  }
  s.header.time = time;
  return s;
}

}  // namespace

TEST(EnergyAnalysis, DeltaStatisticsAreExact) {
  // E_i(t0) = -1 for all; E_i(t1) = -1 * (1 + d_i) with d_i = +-0.1 alternating plus a 0.02 offset.
  const size_t n = 1000;
  std::vector<double> e0(n, -1.0), e1(n);
  for (size_t i = 0; i < n; ++i) e1[i] = -1.0 * (1 + (i % 2 ? 0.1 : -0.1) + 0.02);
  const DiffusionPoint d = energy_diffusion(snapshot_with_energies(e0, 1.0), snapshot_with_energies(e1, 3.0));
  EXPECT_EQ(d.n, n);
  EXPECT_REL_NEAR(d.mean, 0.02, 1e-12);
  EXPECT_REL_NEAR(d.S, 0.1 * std::sqrt(double(n) / double(n - 1)), 1e-12);
  EXPECT_EQ(d.time, 2.0);
}

TEST(EnergyAnalysis, FitRecoversRandomWalk) {
  std::vector<DiffusionPoint> pts;
  for (double t : {0.5, 1.0, 2.0, 4.0, 8.0}) pts.push_back({t, std::sqrt(3e-3 * t), 0, 100});
  const DiffusionFit f = fit_diffusion(pts);
  EXPECT_REL_NEAR(f.D, 3e-3, 1e-12);
  EXPECT_REL_NEAR(f.slope, 0.5, 1e-12);
  EXPECT_LT(f.slope_error, 1e-10);
}

TEST(EnergyAnalysis, ConservationMaxima) {
  CsvTable t;
  t.columns = {"time", "E_tot", "p_x", "p_y", "p_z", "L_x", "L_y", "L_z", "x_cm", "y_cm", "z_cm", "levels", "dt_min"};
  t.rows = {{0, -0.5, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0.1},
            {1, -0.501, 3e-4, 4e-4, 0, 1, 0, 2e-5, 0, 0, 1e-3, 3, 0.025},
            {2, -0.4995, 0, 0, 0, 1, 0, 0, 0, 0, 0, 2, 0.05}};
  const ConservationSummary s = conservation_from_statistics(t, "test");
  EXPECT_REL_NEAR(s.max_rel_energy, 0.002, 1e-9);
  EXPECT_REL_NEAR(s.max_momentum, 5e-4, 1e-9);
  EXPECT_REL_NEAR(s.max_angular_momentum, 2e-5, 1e-9);
  EXPECT_REL_NEAR(s.max_com_shift, 1e-3, 1e-9);
  EXPECT_EQ(s.max_levels, 3);
  EXPECT_EQ(s.min_step, 0.025);
}
