#include "box.hpp"

#include <cmath>

#include "cooling_table.hpp"
#include "error.hpp"
#include "linear_field.hpp"
#include "log.hpp"
#include "spectrum_params.hpp"

namespace protogal {

void box_declare_params(Parameters& p) {
  // Planck-like defaults, with the baryon oscillations.
  declare_cosmology_params(p, "Box", {.omega0 = "0.3", .omega_lambda = "0.7", .omega_baryon = "0.045",
                                      .hubble = "0.7", .spectral_index = "0.96", .sigma8 = "0.8",
                                      .transfer = "eisenstein-hu"});
  p.declare({.section = "Box", .key = "size", .type = ParamType::real, .default_value = "25", .unit = "Mpc/h (comoving)",
             .doc = "side of the periodic box", .min = 1e-3});
  p.declare({.section = "Box", .key = "N", .type = ParamType::integer, .default_value = "32",
             .doc = "particles per side and species (even): N^3 dark matter, and N^3 gas with Box:gas", .min = 4.0,
             .max = 2048.0});
  p.declare({.section = "Box", .key = "gas", .type = ParamType::boolean, .default_value = "false",
             .doc = "add N^3 gas particles (the baryon fraction OmegaBaryon / Omega0 of the mass) half a cell from the "
                    "dark matter"});
  p.declare({.section = "Box", .key = "z_start", .type = ParamType::real, .default_value = "49",
             .doc = "redshift of the initial conditions", .min = 0.0, .max = 1e4});
  p.declare({.section = "Box", .key = "lpt_order", .type = ParamType::integer, .default_value = "2",
             .doc = "1: Zel'dovich displacements and velocities; 2: second-order Lagrangian perturbation theory (2LPT)",
             .min = 1.0, .max = 2.0});
  p.declare({.section = "Box", .key = "seed", .type = ParamType::integer, .default_value = "1",
             .doc = "seed of the white noise (the field does not depend on the thread count)", .min = 0.0});
  p.declare({.section = "Box", .key = "fixed_amplitude", .type = ParamType::boolean, .default_value = "false",
             .doc = "every mode with |delta_k|^2 = P(k) exactly, random phases (Angulo & Pontzen 2016)"});
  p.declare({.section = "Box", .key = "inverted", .type = ParamType::boolean, .default_value = "false",
             .doc = "every phase turned by pi: with the same seed, the partner of a paired simulation"});
  p.declare({.section = "Box", .key = "T_start", .type = ParamType::real, .default_value = "0", .unit = "K",
             .doc = "initial gas temperature; 0: the adiabatic gas decoupled from the CMB at z = 150, "
                    "T = 2.725 K (1 + z)^2 / 151", .min = 0.0});
}

namespace {

/// Omega_m(a) of a flat or curved background: Omega0 a^-3 / E(a)^2.
double omega_matter_at(const Cosmology& c, const Background& bg, double a) {
  const double e = bg.E(a);
  return c.omega0 / (a * a * a * e * e);
}

}  // namespace

Snapshot box_make(const Parameters& prm) {
  const Cosmology cosmo = cosmology_from_params(prm, "Box");
  const PowerSpectrum P = spectrum_from_params(prm, "Box");
  UnitSystem units;
  units.G = units.G_from_units();  // GADGET defaults: kpc/h, 1e10 Msun/h, km/s
  const int n = static_cast<int>(prm.integer("Box", "N"));
  if (n % 2) throw InputError(log::format("Box:N must be even (it is %d): the field's grid has N cells a side", n));
  const double L = prm.real("Box", "size");  // Mpc/h
  const double z = prm.real("Box", "z_start"), a = 1 / (1 + z);
  const bool gas = prm.boolean("Box", "gas");
  const int order = static_cast<int>(prm.integer("Box", "lpt_order"));
  const FieldRealisation how{.fixed_amplitude = prm.boolean("Box", "fixed_amplitude"),
                             .inverted = prm.boolean("Box", "inverted")};
  const LinearField field(n, L, P, static_cast<unsigned long>(prm.integer("Box", "seed")), how);

  const Background bg(cosmo, hubble_100_internal(units));
  const double D1 = bg.growth(a), f1 = bg.growth_rate(a), H = bg.hubble(a);
  const double om = omega_matter_at(cosmo, bg, a);
  // Second order (Bouchet et al. 1995): D2 = -3/7 D1^2 Omega_m^-1/143, f2 = 2 Omega_m^6/11.
  const double D2 = order == 2 ? -3.0 / 7.0 * D1 * D1 * std::pow(om, -1.0 / 143) : 0.0;
  const double f2 = 2 * std::pow(om, 6.0 / 11);

  const size_t n3 = size_t(n) * n * n, nd = n3, ng = gas ? n3 : 0;
  const double cell = L / n;  // Mpc/h
  const double side = L * 1e3, cell_kpc = cell * 1e3;
  const double rho_mean = bg.mean_matter_density(units.G);
  const double fb = gas ? cosmo.omega_baryon / cosmo.omega0 : 0.0;
  const double cell_mass = rho_mean * cell_kpc * cell_kpc * cell_kpc;
  double T = prm.real("Box", "T_start");
  if (T <= 0) T = 2.725 * (1 + z) * (1 + z) / 151;
  const double u0 = CoolingTable::primordial(0.76).internal_energy(T) / units.specific_energy_cgs();

  Snapshot snap;
  ParticleStore& p = snap.particles;
  p.resize(ng + nd, ng);
  // Gas first, then dark matter: ParticleStore keeps the gas at the front.
  for (int species = 0; species < (gas ? 2 : 1); ++species) {
    const bool is_gas = gas && species == 0;
    const Vec3 shift = is_gas ? Vec3(Vec3::Constant(0.5 * cell)) : Vec3(Vec3::Zero());
    const auto s1 = field.displacement(shift);
    std::array<std::vector<double>, 3> s2;
    if (order == 2) s2 = field.second_order_displacement(shift);
    const size_t first = is_gas ? 0 : ng;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int l = 0; l < n; ++l) {
          const size_t c = (size_t(i) * n + j) * n + l, idx = first + c;
          const Vec3 q = Vec3(i, j, l) * cell_kpc + shift * 1e3;
          Vec3 disp, vel;
          for (int d = 0; d < 3; ++d) {
            const double first_order = D1 * s1[d][c] * 1e3, second = order == 2 ? D2 * s2[d][c] * 1e3 : 0.0;
            disp[d] = first_order + second;
            vel[d] = a * H * (f1 * first_order + f2 * second);  // peculiar velocity, km/s
          }
          Vec3 x = q + disp;
          for (int d = 0; d < 3; ++d) x[d] -= side * std::floor(x[d] / side);
          p.pos[idx] = x;
          p.vel[idx] = vel / std::sqrt(a);  // GADGET's velocity variable
          p.type[idx] = is_gas ? type_gas : type_dm;
          p.softening_class[idx] = p.type[idx];
          p.id[idx] = idx + 1;
          p.mass[idx] = (is_gas ? fb : 1 - fb) * cell_mass;
          if (is_gas) {
            p.internal_energy[idx] = u0;
            p.density[idx] = fb * rho_mean;
            p.smoothing_length[idx] = cell_kpc;  // about 64 neighbours' reach; the simulator solves for h
          }
        }
  }
  snap.header.time = a;
  snap.header.redshift = z;
  snap.header.comoving = true;
  snap.header.has_cosmology = true;
  snap.header.cosmology = cosmo;
  snap.header.units = units;
  snap.header.box_size = side;
  log::info(log::format("cdm box: %zu gas + %zu DM in %g Mpc/h, z = %g, %s; D1 = %.5f, f1 = %.4f%s; particle mass "
                        "%.4g (DM) Msun/h",
                        ng, nd, L, z, order == 2 ? "2LPT" : "Zel'dovich", D1, f1,
                        order == 2 ? log::format(", D2 = %.4g, f2 = %.4f", D2, f2).c_str() : "",
                        (1 - fb) * cell_mass * 1e10));
  return snap;
}

}  // namespace protogal
