// A 3-D Sod shock tube against the exact Riemann solution (no gravity). Left: rho = 1,
// P = 1; right: rho = 0.125, P = 0.1; gamma = 5/3; equal-mass particles on cubic lattices
// of spacing d and 2d. The slab has free surfaces; by t = 0.12 their rarefactions (sound
// speed <= 1.3) have not reached the analysed core |y|, |z| < 0.2, -0.3 < x < 0.35.
#include <gtest/gtest.h>

#include <filesystem>

#include "csv.hpp"
#include "exact_riemann.hpp"
#include "log.hpp"
#include "sim_fixture.hpp"
#include "simulation.hpp"
#include "test_util.hpp"

using namespace protogal;
using protogal_test::ExactRiemann;
namespace fs = std::filesystem;

TEST(ShockTube, SodMatchesExactSolution) {
  const fs::path dir = protogal_test::fresh_test_dir("sod", "run");
  const double gamma = 5.0 / 3.0, d = 1.0 / 40, half_x = 0.6, half_w = 0.4;
  std::vector<Vec3> pos;
  std::vector<double> u;
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? d : 2 * d;
    const double rho = side == 0 ? 1.0 : 0.125, P = side == 0 ? 1.0 : 0.1;
    const int nx = static_cast<int>(std::lround(half_x / s)), nw = static_cast<int>(std::lround(2 * half_w / s));
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nw; ++j)
        for (int k = 0; k < nw; ++k) {
          const double x = side == 0 ? -half_x + (i + 0.5) * s : (i + 0.5) * s;
          pos.emplace_back(x, -half_w + (j + 0.5) * s, -half_w + (k + 0.5) * s);
          u.push_back(P / ((gamma - 1) * rho));
        }
  }
  Snapshot ic;
  ic.particles.resize(pos.size(), pos.size());
  for (size_t i = 0; i < pos.size(); ++i) {
    auto& p = ic.particles;
    p.type[i] = type_gas;
    p.id[i] = i + 1;
    p.mass[i] = d * d * d;
    p.pos[i] = pos[i];
    p.internal_energy[i] = u[i];
  }
  ic.header.units.G = 1;
  const std::string ics = (dir / "ics.hdf5").string();
  write_snapshot(ics, ic, nullptr, false);

  ASSERT_EQ(protogal_test::run_simulation(protogal_test::test_run_params(
                ics, (dir / "out").string(), 0.12, {{"Gravity:enabled", "false"}, {"TimeIntegration:max_step", "0.01"}})),
            0);
  const Snapshot s = read_snapshot((dir / "out" / "snap_0001.hdf5").string());
  ASSERT_EQ(s.header.time, 0.12);

  // Particle by particle over the core: L1 norms of density and x-velocity errors.
  const ExactRiemann exact({1.0, 0.0, 1.0}, {0.125, 0.0, 0.1}, gamma);
  const auto& p = s.particles;
  double l1_rho = 0, l1_v = 0;
  size_t used = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec3& x = p.pos[i];
    if (std::fabs(x[1]) > 0.2 || std::fabs(x[2]) > 0.2 || x[0] <= -0.3 || x[0] >= 0.35) continue;
    const auto e = exact.sample(x[0] / 0.12);
    l1_rho += std::fabs(p.density[i] - e.rho);
    l1_v += std::fabs(p.vel[i][0] - e.u);
    ++used;
  }
  ASSERT_GT(used, 1000u);
  l1_rho /= double(used);
  l1_v /= double(used);
  RecordProperty("L1_density", std::to_string(l1_rho));
  RecordProperty("L1_velocity", std::to_string(l1_v));
  // The reference itself: across its shock (between x/t = u* and the right state) the
  // Rankine-Hugoniot conditions hold: mass and momentum fluxes in the shock frame agree.
  {
    double lo = exact.u_star() + 1e-9, hi = 10;
    for (int it = 0; it < 200; ++it) {  // shock position: where rho drops to the right state
      const double mid = 0.5 * (lo + hi);
      (exact.sample(mid).rho > 0.125 * (1 + 1e-12) ? lo : hi) = mid;
    }
    const double S = 0.5 * (lo + hi);
    const auto a = exact.sample(S - 1e-6), b = exact.sample(S + 1e-6);
    EXPECT_REL_NEAR(a.rho * (a.u - S), b.rho * (b.u - S), 1e-6);
    EXPECT_REL_NEAR(a.rho * (a.u - S) * (a.u - S) + a.p, b.rho * (b.u - S) * (b.u - S) + b.p, 1e-6);
  }
  // Measured (d = 1/40, 64 neighbours, alpha = 1, beta = 2): L1(rho) = 0.0169, L1(v_x) = 0.0317,
  // mostly from the smeared shock and contact; bounds 1.5x those.
  EXPECT_LT(l1_rho, 0.025);
  EXPECT_LT(l1_v, 0.048);
}
