#include "rotating.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "error.hpp"
#include "log.hpp"
#include "placement.hpp"
#include "spin.hpp"

namespace protogal {

UnitSystem rotating_units() {
  UnitSystem u;
  u.length_cm = constants::kpc_cm;
  u.velocity_cm_per_s = constants::kpc_cm / (4.71e6 * constants::year_s);
  u.mass_g = u.velocity_cm_per_s * u.velocity_cm_per_s * u.length_cm / constants::G_cgs;
  u.G = 1.0;
  return u;
}

void rotating_declare_params(Parameters& p) {
  p.declare({.section = "Rotating", .key = "N_gas", .type = ParamType::integer, .default_value = "2000",
             .doc = "number of gas particles", .min = 1.0, .max = 2e9});
  p.declare({.section = "Rotating", .key = "N_dm", .type = ParamType::integer, .default_value = "2000",
             .doc = "number of dark-matter particles", .min = 1.0, .max = 2e9});
  p.declare({.section = "Rotating", .key = "mass", .type = ParamType::real, .default_value = "1e12", .unit = "Msun",
             .doc = "total mass (gas + dark matter)", .min = 1e-300});
  p.declare({.section = "Rotating", .key = "radius", .type = ParamType::real, .default_value = "100", .unit = "kpc",
             .doc = "radius of the rho ~ 1/r sphere", .min = 1e-300});
  p.declare({.section = "Rotating", .key = "gas_fraction", .type = ParamType::real, .default_value = "0.1",
             .doc = "gas mass fraction", .min = 1e-6, .max = 1.0});
  p.declare({.section = "Rotating", .key = "T0", .type = ParamType::real, .default_value = "1000", .unit = "K",
             .doc = "initial gas temperature", .min = 0.0});
  p.declare({.section = "Rotating", .key = "mu", .type = ParamType::real, .default_value = "1.22",
             .doc = "mean molecular weight for T0 (neutral primordial gas)", .min = 0.1});
  p.declare({.section = "Rotating", .key = "lambda", .type = ParamType::real, .default_value = "0.1",
             .doc = "spin parameter J |E|^1/2 / (G M^5/2) of the realised particles", .min = 0.0, .max = 0.3});
  p.declare({.section = "Rotating", .key = "softening_gas", .type = ParamType::real, .default_value = "2", .unit = "kpc",
             .doc = "Plummer-equivalent gas softening used for E in lambda (set the same in the simulation)", .min = 0.0});
  p.declare({.section = "Rotating", .key = "softening_dm", .type = ParamType::real, .default_value = "5", .unit = "kpc",
             .doc = "Plummer-equivalent dark-matter softening used for E in lambda", .min = 0.0});
  p.declare({.section = "Rotating", .key = "placement", .type = ParamType::string, .default_value = "grid",
             .doc = "grid: stretched lattice (dark matter on the same lattice, rotated); random", .choices = {"grid", "random"}});
  p.declare({.section = "Rotating", .key = "seed", .type = ParamType::integer, .default_value = "1",
             .doc = "random seed (placement: random)", .min = 0.0});
}

}  // namespace protogal

namespace protogal {

Snapshot rotating_make(const Parameters& prm) {
  const UnitSystem units = rotating_units();
  const size_t ng = static_cast<size_t>(prm.integer("Rotating", "N_gas"));
  const size_t nd = static_cast<size_t>(prm.integer("Rotating", "N_dm"));
  const double M = prm.real("Rotating", "mass") * constants::solar_mass_g / units.mass_g;
  const double R = prm.real("Rotating", "radius") * constants::kpc_cm / units.length_cm;
  const double fg = prm.real("Rotating", "gas_fraction");
  const double lambda = prm.real("Rotating", "lambda");
  const bool grid = prm.string("Rotating", "placement") == "grid";
  Rng rng(static_cast<unsigned long>(prm.integer("Rotating", "seed")));
  auto radius = [&](double q) { return R * std::sqrt(q); };  // rho ~ 1/r: M(<r) ~ r^2
  std::vector<Vec3> gas = grid ? place_stretched_grid(ng, radius) : place_random(ng, radius, rng.get());
  std::vector<Vec3> dm = grid ? place_stretched_grid(nd, radius) : place_random(nd, radius, rng.get());
  if (grid) {  // the same lattice for both species, turned so that no dark-matter particle sits on a gas one
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.6, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    for (auto& x : dm) x = rot * x;
  }
  Snapshot snap;
  ParticleStore& p = snap.particles;
  p.resize(ng + nd, ng);
  const double u0 = constants::boltzmann_erg_K * prm.real("Rotating", "T0") /
                    ((5.0 / 3.0 - 1) * prm.real("Rotating", "mu") * constants::proton_mass_g) /
                    units.specific_energy_cgs();
  for (size_t i = 0; i < ng + nd; ++i) {
    const bool is_gas = i < ng;
    p.type[i] = is_gas ? type_gas : type_dm;
    p.softening_class[i] = p.type[i];
    p.id[i] = i + 1;
    p.mass[i] = is_gas ? fg * M / double(ng) : (1 - fg) * M / double(nd);
    p.pos[i] = is_gas ? gas[i] : dm[i - ng];
    if (is_gas) {
      p.internal_energy[i] = u0;
      const double r = std::max(p.pos[i].norm(), 1e-6 * R);
      const double rho = fg * M / (2 * M_PI * R * R * r);
      p.density[i] = rho;
      p.smoothing_length[i] = 0.5 * std::cbrt(3 * 64 * p.mass[i] / (4 * M_PI * rho));
    }
  }
  // Solid-body rotation v = omega z x r from rest (docs/physics.md#rotating-collapse: omega = 0.374 sqrt(GM/R^3)
  // gives lambda = 0.1 for the continuous profile).
  const double eg = prm.real("Rotating", "softening_gas") * constants::kpc_cm / units.length_cm;
  const double ed = prm.real("Rotating", "softening_dm") * constants::kpc_cm / units.length_cm;
  for (auto& v : p.vel) v = Vec3::Zero();
  const double omega_unit = std::sqrt(units.G * M / (R * R * R));
  const SolidBodySpin spin = solid_body_spin(p, lambda, units.G, eg, ed);
  const double omega = spin.omega;
  for (size_t i = 0; i < p.size(); ++i) p.vel[i] = omega * Vec3(0, 0, 1).cross(p.pos[i]);
  snap.header.units = units;
  log::info(log::format("rotating 1/r sphere: %zu gas + %zu DM, M = %g (%.3e Msun), R = %g kpc, T0 = %g K, "
                        "omega = %.4f sqrt(GM/R^3), lambda = %.5f",
                        ng, nd, M, prm.real("Rotating", "mass"), R, prm.real("Rotating", "T0"), omega / omega_unit,
                        spin.lambda));
  return snap;
}

}  // namespace protogal
