// Radial profiles, the 1-D Evrard reference (its conversion checked by its own mass and
// energy) and SPH sampling errors of the two placements (paper Tables 2-3).
#include <gtest/gtest.h>

#include "data_files.hpp"
#include "evrard.hpp"
#include "profile.hpp"
#include "test_util.hpp"

using namespace protogal;

namespace {

Snapshot evrard(size_t n, const char* placement) {
  Parameters p;
  evrard_declare_params(p);
  p.set("Evrard", "N", std::to_string(n));
  p.set("Evrard", "placement", placement);
  p.resolve();
  return evrard_make(p);
}

}  // namespace

TEST(Profile, RecoversAnalyticDensity) {
  // The Evrard initial conditions carry the analytic density 1/(2 pi r); shell means of
  // it must come back, and the particle counts must follow M(<r) = r^2.
  const Snapshot s = evrard(20000, "grid");
  const auto bins = gas_radial_profile(s, Vec3::Zero(), 0.1, 0.9, 8, 5.0 / 3.0);
  for (const auto& b : bins) {
    EXPECT_REL_NEAR(b.density, 1.0 / (2 * M_PI * b.r), 0.01) << "r = " << b.r;
    EXPECT_REL_NEAR(double(b.n) / 20000, b.r_hi * b.r_hi - b.r_lo * b.r_lo, 0.01) << "r = " << b.r;
    EXPECT_REL_NEAR(b.internal_energy, 0.05, 1e-12);
    EXPECT_EQ(b.radial_velocity, 0.0);
  }
}

TEST(Profile, PpmReferenceConservesMassAndEnergy) {
  const std::string path = resolve_data_file("ppm1oaf_SM93_t0.8", kEvrardReferences, "test");
  const ReferenceProfile ref = read_ppm_reference(path);
  // Shell integrals (midpoint rule on the file's 350 zones): docs/physics.md#evrard-reference quotes M = 1.002
  // and E_tot = -0.616 with e = 0.1054811 against the exact -0.6167.
  double M = 0, Eth = 0, Ekin = 0, Epot = 0;
  for (size_t k = 0; k < ref.r.size(); ++k) {
    const double r0 = k == 0 ? 0.0 : 0.5 * (ref.r[k - 1] + ref.r[k]);
    const double r1 = k + 1 < ref.r.size() ? 0.5 * (ref.r[k] + ref.r[k + 1]) : ref.r[k];
    const double dV = 4.0 / 3.0 * M_PI * (r1 * r1 * r1 - r0 * r0 * r0);
    const double dm = ref.density[k] * dV;
    Epot -= (M + 0.5 * dm) * dm / ref.r[k];
    M += dm;
    Eth += 1.5 * ref.pressure[k] * dV;
    Ekin += 0.5 * dm * ref.velocity[k] * ref.velocity[k];
  }
  EXPECT_REL_NEAR(M, 1.002, 3e-3);
  EXPECT_REL_NEAR(Eth + Ekin + Epot, -0.6167, 0.01) << "E_th " << Eth << " E_kin " << Ekin << " E_pot " << Epot;
  EXPECT_REL_NEAR(ref.density_at(0.5020), 0.440, 0.01);  // docs/physics.md#evrard-reference table
}

TEST(Profile, StretchedGridSamplesBetterThanRandom) {
  // Paper Tables 2-3: particles with r < 0.7 of a 4000-particle Evrard sphere, N_ngb = 64.
  // Measured: grid unity 1.0016 +- 0.018, gradient 0.027; random 0.988 +- 0.122, gradient 0.32.
  const SamplingErrors grid = sph_sampling_errors(evrard(4000, "grid"), Vec3::Zero(), 0.7, 64);
  const SamplingErrors rnd = sph_sampling_errors(evrard(4000, "random"), Vec3::Zero(), 0.7, 64);
  EXPECT_GT(grid.unity.n, 1800u);
  EXPECT_NEAR(grid.unity.mean, 1.0, 0.01);
  EXPECT_LT(grid.unity.sd, 0.03);
  EXPECT_LT(grid.gradient.mean, 0.05);
  EXPECT_GT(rnd.unity.sd, 3 * grid.unity.sd);
  EXPECT_GT(rnd.gradient.mean, 5 * grid.gradient.mean);
}
