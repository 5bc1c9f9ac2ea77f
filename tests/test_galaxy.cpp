// Rotation curves against a singular isothermal sphere, shrinking-sphere centres, and
// hot-gas fractions with the cooling module's temperatures.
#include <gtest/gtest.h>
#include <gsl/gsl_rng.h>

#include "galaxy.hpp"
#include "placement.hpp"
#include "test_util.hpp"

using namespace protogal;

namespace {

/// A singular isothermal sphere (M(<r) = M r/R) of n particles, the first n_gas gas.
ParticleStore sis(size_t n, size_t n_gas, double M, double R, const Vec3& centre, unsigned long seed) {
  ParticleStore p;
  p.resize(n, n_gas);
  Rng rng(seed);
  for (size_t i = 0; i < n; ++i) {
    p.type[i] = i < n_gas ? type_gas : type_dm;
    p.id[i] = i + 1;
    p.mass[i] = i < n_gas ? 0.1 * M / double(n_gas) : 0.9 * M / double(n - n_gas);
    p.pos[i] = centre + R * gsl_rng_uniform_pos(rng.get()) * random_direction(rng.get());
  }
  return p;
}

}  // namespace

TEST(Galaxy, RotationCurveOfIsothermalSphereIsFlat) {
  // V_c = (G M / R)^1/2 at every radius, for gas and dark matter in proportion to their
  // masses. Bins hold >= 2000 particles, so Poisson noise in M(<r) is < 2.3%, < 1.2% in V_c.
  const double G = 4.3e4, M = 100, R = 50;
  const ParticleStore p = sis(40000, 20000, M, R, Vec3::Zero(), 3);
  for (const auto& b : rotation_curve(p, Vec3::Zero(), 2.5, 50, 10, true, G)) {
    EXPECT_REL_NEAR(b.vc_all, std::sqrt(G * M / R), 0.025) << "r = " << b.r;
    EXPECT_REL_NEAR(b.vc_gas, std::sqrt(0.1 * G * M / R), 0.025) << "r = " << b.r;
    EXPECT_REL_NEAR(b.vc_dm, std::sqrt(0.9 * G * M / R), 0.025) << "r = " << b.r;
  }
  const auto lin = rotation_curve(p, Vec3::Zero(), 0, 50, 5, false, G);
  EXPECT_REL_NEAR(lin.back().m_all, p.total_mass(), 1e-12);  // every particle lies inside r = R
}

TEST(Galaxy, ShrinkingSpheresFindTheDensityPeak) {
  // An SIS centred at (30, -20, 10) plus a uniform background of the same mass in a 200-wide
  // cube: the centre of mass is pulled towards the cube's centre, the density peak is not.
  const Vec3 c(30, -20, 10);
  ParticleStore p = sis(20000, 0, 1, 20, c, 5);
  Rng rng(9);
  const size_t nb = 20000;
  const size_t n0 = p.size();
  p.resize(n0 + nb, 0);
  for (size_t i = 0; i < nb; ++i) {
    p.type[n0 + i] = type_dm;
    p.id[n0 + i] = n0 + i + 1;
    p.mass[n0 + i] = 1.0 / double(nb);
    p.pos[n0 + i] = Vec3(200 * gsl_rng_uniform(rng.get()) - 100, 200 * gsl_rng_uniform(rng.get()) - 100,
                         200 * gsl_rng_uniform(rng.get()) - 100);
  }
  const Vec3 found = shrinking_sphere_centre(p, Vec3::Zero(), 150);
  EXPECT_LT((found - c).norm(), 0.5) << found.transpose();
}

TEST(Galaxy, ShrinkingSpheresIgnoreFarFlungParticles) {
  // A damaged or foreign file: one coordinate at -1.3e306 (its square overflows), one at
  // 1.7e308 (its mass-weighted sum overflows), a NaN, and a heavy particle 1e12 away. The
  // centre must be the one found without them (to rounding), and finite.
  const Vec3 c(30, -20, 10);
  ParticleStore p = sis(20000, 0, 1, 20, c, 5);
  const Vec3 clean = shrinking_sphere_centre(p);
  EXPECT_LT((clean - c).norm(), 0.5) << clean.transpose();
  const size_t n0 = p.size();
  p.resize(n0 + 4, 0);
  const Vec3 far[4] = {Vec3(-1.3e306, 0, 0), Vec3(0, 1.7e308, 0), Vec3(std::nan(""), 0, 0), Vec3(0, 0, 1e12)};
  for (size_t k = 0; k < 4; ++k) {
    p.type[n0 + k] = type_dm;
    p.id[n0 + k] = n0 + k + 1;
    p.mass[n0 + k] = k == 3 ? 1.0 : 1e-4;
    p.pos[n0 + k] = far[k];
  }
  const Vec3 found = shrinking_sphere_centre(p);
  ASSERT_TRUE(found.allFinite());
  EXPECT_LT((found - clean).norm(), 1e-9) << found.transpose() << " against " << clean.transpose();
}

TEST(Galaxy, HotGasFractionUsesEquilibriumTemperatures) {
  const CoolingTable table = CoolingTable::primordial(0.76);
  ParticleStore p;
  p.resize(4, 4);
  for (int i = 0; i < 4; ++i) {
    p.type[i] = type_gas;
    p.id[i] = i + 1;
  }
  p.mass = {1, 2, 3, 4};
  p.pos = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(5, 0, 0), Vec3(10, 0, 0)};
  const double T[4] = {1e4, 2e4, 5e4, 1e6};  // u from the same table, so T(u) must give them back
  for (int i = 0; i < 4; ++i) p.internal_energy[i] = table.internal_energy(T[i]) / 1e10;  // u in (km/s)^2
  const HotGas all = hot_gas(p, table, 1e10, 3e4, Vec3::Zero(), 0);
  EXPECT_DOUBLE_EQ(all.gas_mass, 10);
  EXPECT_DOUBLE_EQ(all.hot_mass, 7);
  const HotGas inner = hot_gas(p, table, 1e10, 3e4, Vec3::Zero(), 6);
  EXPECT_DOUBLE_EQ(inner.fraction(), 0.5);
}

TEST(Galaxy, HotGasFromAnotherCodesElectronAbundance) {
  // Two gas particles with the same u = 421 (km/s)^2: T = 2.0e4 K if fully ionised
  // (x_e = 1.158, mu = 0.588) but 4.15e4 K if neutral (x_e = 0, mu = 1.22), on either side
  // of 3e4 K. With the file's ElectronAbundance the second is hot and the first is not.
  const CoolingTable table = CoolingTable::primordial(0.76);
  ParticleStore p;
  p.resize(2, 2);
  for (int i = 0; i < 2; ++i) {
    p.type[i] = type_gas;
    p.mass[i] = 1;
    p.internal_energy[i] = 421;
  }
  const std::vector<double> ne = {1.158, 0.0};
  const HotGas h = hot_gas(p, table, 1e10, 3e4, Vec3::Zero(), 0, &ne);
  EXPECT_EQ(h.hot_mass, 1.0);
  EXPECT_EQ(h.gas_mass, 2.0);
  const double mu_ionised = 4 / (1 + 3 * 0.76 + 4 * 0.76 * 1.158);
  EXPECT_NEAR(mu_ionised, 0.588, 0.001);
  // A diatomic-like gamma = 7/5 scales both temperatures by 0.4/0.667 = 0.6: the neutral
  // particle (2.49e4 K) is no longer hot.
  CoolingTable stiff = CoolingTable::primordial(0.76);
  stiff.set_gamma(1.4);
  EXPECT_EQ(hot_gas(p, stiff, 1e10, 3e4, Vec3::Zero(), 0, &ne).hot_mass, 0.0);
  EXPECT_EQ(hot_gas(p, stiff, 1e10, 2.4e4, Vec3::Zero(), 0, &ne).hot_mass, 1.0);
}
