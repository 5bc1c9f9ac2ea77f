// The rotating 1/r sphere (paper Sect. 4.3; docs/physics.md#rotating-collapse): units, masses, temperature and
// the spin of the realised particles.
#include <gtest/gtest.h>

#include <numeric>

#include "gravity_direct.hpp"
#include "rotating.hpp"
#include "softening.hpp"
#include "test_util.hpp"

using namespace protogal;

TEST(RotatingSphere, UnitsMassesAndSpin) {
  const UnitSystem u = rotating_units();
  // docs/physics.md#rotating-collapse: with kpc and 4.71 Myr, G = 1 needs 1.002e10 Msun and 207.6 km/s.
  EXPECT_REL_NEAR(u.mass_g / constants::solar_mass_g, 1.002e10, 1e-3);
  EXPECT_REL_NEAR(u.velocity_cm_per_s / 1e5, 207.6, 1e-3);
  EXPECT_REL_NEAR(u.G_from_units(), 1.0, 1e-12);

  Parameters prm;
  rotating_declare_params(prm);
  prm.resolve();
  const Snapshot s = rotating_make(prm);
  const ParticleStore& p = s.particles;
  ASSERT_EQ(p.count(type_gas), 2000u);
  ASSERT_EQ(p.count(type_dm), 2000u);
  double mg = 0, m = 0, rmax = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    m += p.mass[i];
    if (p.type[i] == type_gas) mg += p.mass[i];
    rmax = std::max(rmax, p.pos[i].norm());
  }
  EXPECT_REL_NEAR(m * u.mass_g / constants::solar_mass_g, 1e12, 1e-9);
  EXPECT_REL_NEAR(mg / m, 0.1, 1e-12);
  EXPECT_LT(rmax, 100.0);
  // T0 = 1000 K with mu = 1.22: u = 2.35e-4 internal units (docs/physics.md#rotating-collapse).
  EXPECT_REL_NEAR(p.internal_energy[0], 2.35e-4, 5e-3);

  // The spin, measured here independently of the generator: J about the centre of mass,
  // E = K + U + W with direct-summation potentials (softening 2 and 5 kpc).
  std::vector<double> support(p.size());
  for (size_t i = 0; i < p.size(); ++i) support[i] = kSplineSupportPerPlummer * (p.type[i] == type_gas ? 2.0 : 5.0);
  std::vector<uint32_t> all(p.size());
  std::iota(all.begin(), all.end(), 0u);
  std::vector<Vec3> acc;
  std::vector<double> pot;
  gravity_direct(p.pos, p.mass, support, 1.0, all, acc, pot);
  Vec3 J = Vec3::Zero();
  double E = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    J += p.mass[i] * p.pos[i].cross(p.vel[i]);
    E += p.mass[i] * (0.5 * p.vel[i].squaredNorm() + 0.5 * pot[i] + (p.type[i] == type_gas ? p.internal_energy[i] : 0));
  }
  const double lambda = J.norm() * std::sqrt(std::fabs(E)) / std::pow(m, 2.5);
  EXPECT_REL_NEAR(lambda, 0.1, 0.01);
  // Solid-body rotation about z, with omega near the continuous model's 0.374 sqrt(GM/R^3)
  // (docs/physics.md#rotating-collapse; the discrete, softened sphere differs by a little).
  double Iz = 0;
  for (size_t i = 0; i < p.size(); ++i) Iz += p.mass[i] * (p.pos[i][0] * p.pos[i][0] + p.pos[i][1] * p.pos[i][1]);
  const double omega = J[2] / Iz;  // v = omega z x r gives J_z = omega I_z exactly
  EXPECT_REL_NEAR(omega / std::sqrt(m / 1e6), 0.374, 0.02);
  for (size_t i = 0; i < p.size(); i += 97) EXPECT_NEAR((p.vel[i] - omega * Vec3(-p.pos[i][1], p.pos[i][0], 0)).norm(), 0, 1e-12);
  // The lattice's small products of inertia tilt J by ~1e-3 rad off the rotation axis.
  EXPECT_GT(J[2] / J.norm(), 0.9999);
}
