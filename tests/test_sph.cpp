// SPH: kernel normalisation and gradient, density and neighbour numbers on a lattice, and
// conservation of momentum and energy by one force evaluation (to rounding).
#include <gtest/gtest.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <numeric>

#include "hydro/sph.hpp"
#include "kernel.hpp"
#include "test_util.hpp"

using namespace protogal;

namespace {

/// Gas-only store; the SPH state "now" is the store's own (everyone synchronised).
struct GasSetup {
  ParticleStore p;
  Octree tree;
  SphState now;
  HydroParams prm;
  std::vector<uint32_t> all;

  explicit GasSetup(std::vector<Vec3> pos, double mass) {
    const size_t n = pos.size();
    p.resize(n, n);
    for (size_t i = 0; i < n; ++i) {
      p.type[i] = type_gas;
      p.id[i] = i + 1;
      p.mass[i] = mass;
      p.pos[i] = pos[i];
      p.internal_energy[i] = 1.0;
    }
    all.resize(n);
    std::iota(all.begin(), all.end(), 0u);
    now.resize(n);
  }
  void sync_now() {
    for (size_t i = 0; i < p.size(); ++i) {
      now.v[i] = p.vel[i];
      now.u[i] = p.internal_energy[i];
      now.rho[i] = p.density[i];
      now.h[i] = p.smoothing_length[i];
      now.omega[i] = p.grad_h_omega[i];
    }
    now.update_eos(p, prm);
  }
  void density() {
    tree.build(p.pos, p.mass, std::vector<double>(p.size(), 0.01), 8);
    sync_now();
    sph_density(p, tree, all, prm, now);
    sync_now();
  }
  void forces() {
    for (auto& a : p.acc) a = Vec3::Zero();
    sph_forces(p, tree, all, prm, now);
  }
};

std::vector<Vec3> lattice(int n, double spacing) {
  std::vector<Vec3> pos;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) pos.emplace_back(i * spacing, j * spacing, k * spacing);
  return pos;
}

}  // namespace

TEST(Kernel, NormalisedWithConsistentDerivatives) {
  gsl_integration_workspace* ws = gsl_integration_workspace_alloc(1000);
  gsl_function f;
  f.function = [](double r, void*) { return 4 * M_PI * r * r * kernel_w<CubicSplineKernel>(r, 0.7); };
  f.params = nullptr;
  double integral, err;
  gsl_integration_qags(&f, 0, 2 * 0.7, 1e-13, 1e-13, 1000, ws, &integral, &err);
  gsl_integration_workspace_free(ws);
  EXPECT_REL_NEAR(integral, 1.0, 1e-10);
  for (double r = 0.01; r < 1.45; r += 0.037) {
    const double h = 0.7, d = 1e-6;
    const double num = (kernel_w<CubicSplineKernel>(r + d, h) - kernel_w<CubicSplineKernel>(r - d, h)) / (2 * d);
    EXPECT_NEAR(kernel_dw<CubicSplineKernel>(r, h), num, 1e-7) << "r = " << r;
    const double numh = (kernel_w<CubicSplineKernel>(r, h + d) - kernel_w<CubicSplineKernel>(r, h - d)) / (2 * d);
    EXPECT_NEAR(kernel_dwdh<CubicSplineKernel>(r, h), numh, 1e-7) << "r = " << r;
  }
  EXPECT_EQ(kernel_w<CubicSplineKernel>(1.4, 0.7), 0.0);
}

TEST(Sph, LatticeDensityAndNeighbourNumbers) {
  // A 20^3 cubic lattice of spacing 0.1 and particle mass 1e-3: rho = 1. Particles at least
  // 2h from the edges see the full lattice.
  for (double ngb : {32.0, 64.0}) {
    GasSetup g(lattice(20, 0.1), 1e-3);
    g.prm.neighbours = ngb;
    g.density();
    int checked = 0;
    for (size_t i = 0; i < g.p.size(); ++i) {
      const Vec3& x = g.p.pos[i];
      const double H = 2 * g.p.smoothing_length[i];
      if ((x.array() < H).any() || (x.array() > 1.9 - H).any()) continue;
      ++checked;
      EXPECT_REL_NEAR(g.p.density[i], 1.0, 0.01) << "N_ngb " << ngb << " particle " << i;
      const double neff = 4 * M_PI / 3 * H * H * H * g.p.density[i] / g.p.mass[i];
      EXPECT_REL_NEAR(neff, ngb, 1.01 * g.prm.neighbour_tolerance);
      EXPECT_NEAR(g.p.grad_h_omega[i], 1.0, 0.05);
    }
    EXPECT_GT(checked, 100);
  }
}

TEST(Sph, ForcesConserveMomentumAndEnergyToRounding) {
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 3);
  std::vector<Vec3> pos(3000);
  for (auto& x : pos) x = Vec3(gsl_rng_uniform(rng), gsl_rng_uniform(rng), gsl_rng_uniform(rng));
  GasSetup g(pos, 1.0 / 3000);
  for (size_t i = 0; i < g.p.size(); ++i) {
    g.p.vel[i] = Vec3(gsl_ran_gaussian(rng, 1), gsl_ran_gaussian(rng, 1), gsl_ran_gaussian(rng, 1));
    g.p.internal_energy[i] = 0.5 + gsl_rng_uniform(rng);
  }
  gsl_rng_free(rng);
  g.prm.balsara = true;
  g.density();
  g.forces();
  Vec3 momentum = Vec3::Zero();
  double power = 0, scale_p = 0, scale_e = 0;
  for (size_t i = 0; i < g.p.size(); ++i) {
    const double m = g.p.mass[i];
    momentum += m * g.p.acc[i];
    scale_p += m * g.p.acc[i].norm();
    power += m * (g.p.vel[i].dot(g.p.acc[i]) + g.p.internal_energy_rate[i]);
    scale_e += m * (std::fabs(g.p.vel[i].dot(g.p.acc[i])) + std::fabs(g.p.internal_energy_rate[i]));
  }
  EXPECT_LT(momentum.norm() / scale_p, 1e-14);
  EXPECT_LT(std::fabs(power) / scale_e, 1e-14);
}
