#include "cdm.hpp"

#include <cmath>

#include "cooling_table.hpp"
#include "error.hpp"
#include "linear_field.hpp"
#include "log.hpp"
#include "placement.hpp"
#include "spectrum_params.hpp"
#include "spin.hpp"

namespace protogal {

void cdm_declare_params(Parameters& p) {
  auto real = [&](const char* key, const char* def, const char* unit, const char* doc, std::optional<double> lo = {},
                  std::optional<double> hi = {}) {
    p.declare({.section = "CDM", .key = key, .type = ParamType::real, .default_value = def, .unit = unit, .doc = doc,
               .min = lo, .max = hi});
  };
  declare_cosmology_params(p, "CDM", {.omega0 = "1", .omega_lambda = "0", .omega_baryon = "0.1", .hubble = "0.5",
                                      .spectral_index = "1", .sigma8 = "0.7", .transfer = "bbks"});
  real("z_start", "30", "", "redshift of the initial conditions", 0.0, 1e4);
  real("radius", "1.46", "Mpc (comoving)", "radius of the sphere kept (physical Mpc at z = 0, no h)", 1e-4);
  real("box", "12", "Mpc (comoving)", "side of the periodic box of the random field (must be well above 2 radius)",
       1e-4);
  p.declare({.section = "CDM", .key = "grid", .type = ParamType::integer, .default_value = "96",
             .doc = "FFT grid cells per side (even)", .min = 4.0, .max = 2048.0});
  p.declare({.section = "CDM", .key = "seed", .type = ParamType::integer, .default_value = "1",
             .doc = "seed of the white noise (the field does not depend on the thread count)", .min = 0.0});
  real("nu", "3", "", "height of the constrained peak: the top-hat-filtered overdensity at the centre is nu sigma_TH(R_f)",
       -20.0, 20.0);
  p.declare({.section = "CDM", .key = "constrain", .type = ParamType::boolean, .default_value = "true",
             .doc = "apply the Hoffman-Ribak constraint (false: an unconstrained realisation)"});
  real("filter_radius", "0", "Mpc (comoving)", "top-hat filter radius R_f of the constraint (0: the sphere's radius)",
       0.0);
  real("filter_mass", "0", "Msun", "filter mass M_f; when > 0 it sets R_f = (3 M_f / (4 pi rho_mean))^1/3", 0.0);
  p.declare({.section = "CDM", .key = "N_gas", .type = ParamType::integer, .default_value = "4000",
             .doc = "number of gas particles (0: dark matter only)", .min = 0.0, .max = 2e9});
  p.declare({.section = "CDM", .key = "N_dm", .type = ParamType::integer, .default_value = "4000",
             .doc = "number of dark-matter particles", .min = 1.0, .max = 2e9});
  real("T0", "1e4", "K", "initial gas temperature (mu from CIE at T0, as the simulator's cooling module)", 1.0);
  real("hydrogen_fraction", "0.76", "", "hydrogen mass fraction X (for mu at T0)", 0.5, 1.0);
  real("lambda", "0.05", "", "spin parameter J|E|^1/2/(G M^5/2) of the whole sphere after rotation (the paper's value "
       "is lost); 0: no rotation added", 0.0, 0.5);
  real("softening_gas", "2", "kpc (physical)", "gas softening for the potential energy in lambda", 0.0);
  real("softening_dm", "5", "kpc (physical)", "dark-matter softening for the potential energy in lambda", 0.0);
}

Snapshot cdm_make(const Parameters& p) {
  CdmReport r;
  return cdm_make(p, r);
}

namespace {

/// The CDM section as the generator's numbers: GADGET units (comoving kpc/h, 1e10 Msun/h,
/// km/s), the field in Mpc/h.
struct CdmSettings {
  Cosmology cosmo;
  UnitSystem units;
  double h = 0, z = 0, a = 0;
  double R = 0;       ///< sphere radius, kpc/h comoving
  double box = 0;     ///< field box, Mpc/h
  int grid = 0;
  size_t ng = 0, nd = 0;
  double rho_mean = 0, fb = 0;  ///< mean matter density (internal units) and baryon fraction

  static CdmSettings from(const Parameters& prm) {
    CdmSettings c;
    c.cosmo = cosmology_from_params(prm, "CDM");
    c.h = c.cosmo.hubble_param;
    c.units.G = c.units.G_from_units();  // GADGET defaults: kpc/h, 1e10 Msun/h, km/s
    c.z = prm.real("CDM", "z_start");
    c.a = 1 / (1 + c.z);
    c.R = prm.real("CDM", "radius") * c.h * 1e3;
    c.box = prm.real("CDM", "box") * c.h;
    if (c.box < 2.5 * c.R * 1e-3)
      throw InputError(log::format("CDM:box (%g Mpc) must be at least 2.5 times CDM:radius (%g Mpc): the sphere must "
                                   "sit well inside the periodic field", prm.real("CDM", "box"),
                                   prm.real("CDM", "radius")));
    c.grid = static_cast<int>(prm.integer("CDM", "grid"));
    if (c.grid % 2) throw InputError("CDM:grid must be even");
    c.ng = static_cast<size_t>(prm.integer("CDM", "N_gas"));
    c.nd = static_cast<size_t>(prm.integer("CDM", "N_dm"));
    c.rho_mean = Background(c.cosmo, hubble_100_internal(c.units)).mean_matter_density(c.units.G);
    c.fb = c.cosmo.omega_baryon / c.cosmo.omega0;
    if (c.ng == 0 && c.fb > 0) log::info("CDM:N_gas = 0: dark matter only, carrying the whole matter density");
    return c;
  }
};

/// Stage 1b: the Hoffman-Ribak constraint on the top-hat-filtered overdensity at the
/// origin (or, unconstrained, what the realisation has there).
void constrain(const Parameters& prm, const CdmSettings& c, const PowerSpectrum& P, LinearField& field,
               CdmReport& rep) {
  double Rf = c.R * 1e-3;
  if (prm.real("CDM", "filter_mass") > 0) {
    const double Mf = prm.real("CDM", "filter_mass") * constants::solar_mass_g / c.units.mass_g * c.h;  // 1e10 Msun/h
    Rf = std::cbrt(3 * Mf / (4 * M_PI * c.rho_mean)) * 1e-3;
  } else if (prm.real("CDM", "filter_radius") > 0) {
    Rf = prm.real("CDM", "filter_radius") * c.h;
  }
  rep.filter_radius = Rf;
  rep.sigma_filter = P.sigma(Rf);
  rep.sigma_filter_grid = std::sqrt(field.filtered_variance(Rf));
  if (prm.boolean("CDM", "constrain")) {
    rep.filtered_before = field.constrain_filtered_value(Rf, prm.real("CDM", "nu") * rep.sigma_filter);
  } else {
    rep.filtered_before = field.filtered_at_origin(Rf);
  }
  rep.filtered_after = field.filtered_at_origin(Rf);
}

/// Stage 2: gas and dark matter on their lattices, displaced by the Zel'dovich
/// approximation, x = q + D s(q), u = a dx/dt = a H f D s (docs/physics.md#cdm-proto-galaxy).
/// Returns the peculiar velocities u; positions, masses and gas state go into `snap`.
std::vector<Vec3> zeldovich_particles(const Parameters& prm, const CdmSettings& c, const LinearField& field,
                                      CdmReport& rep, Snapshot& snap) {
  const size_t ng = c.ng, nd = c.nd;
  const auto disp_grid = field.displacement();
  const double R = c.R, rho_mean = c.rho_mean, fb = c.fb, a = c.a;
  const std::vector<Vec3> qg = ng > 0 ? place_lattice_sphere(ng, R, 0.5) : std::vector<Vec3>{};
  const std::vector<Vec3> qd = place_lattice_sphere(nd, R, 0.0);
  const double cell_volume_gas = ng > 0 ? 4 * M_PI * R * R * R / (3 * double(ng)) : 0;
  const double cell_volume_dm = 4 * M_PI * R * R * R / (3 * double(nd));
  ParticleStore& p = snap.particles;
  p.resize(ng + nd, ng);
  const double u0 = CoolingTable::primordial(prm.real("CDM", "hydrogen_fraction")).internal_energy(prm.real("CDM", "T0")) /
                    c.units.specific_energy_cgs();
  std::vector<Vec3> disp(ng + nd);
  Vec3 mean_disp = Vec3::Zero(), lattice_centre = Vec3::Zero();
  double total = 0;
  for (size_t i = 0; i < ng + nd; ++i) {
    const bool is_gas = i < ng;
    const Vec3 q = is_gas ? qg[i] : qd[i - ng];
    for (int d = 0; d < 3; ++d) disp[i][d] = rep.growth * field.interpolate(disp_grid[d], q * 1e-3) * 1e3;  // kpc/h
    p.type[i] = is_gas ? type_gas : type_dm;
    p.softening_class[i] = p.type[i];
    p.id[i] = i + 1;
    p.mass[i] = is_gas ? fb * rho_mean * cell_volume_gas : (ng > 0 ? 1 - fb : 1.0) * rho_mean * cell_volume_dm;
    mean_disp += p.mass[i] * disp[i];
    lattice_centre += p.mass[i] * q;
    total += p.mass[i];
  }
  // The sphere's bulk shift and flow come from modes larger than itself, whose sources lie
  // outside it, so the mean displacement (and with it the mean velocity) is taken out. The
  // two lattices, cut by the sphere, are not centred on the origin either (10 kpc/h for
  // 1000 + 1000 particles), so the sphere is moved as a whole onto it: the centre of mass
  // at the origin, and the rotation about it, carry no net momentum.
  mean_disp /= total;
  lattice_centre /= total;
  std::vector<Vec3> u_pec(ng + nd);
  for (size_t i = 0; i < ng + nd; ++i) {
    const bool is_gas = i < ng;
    const Vec3 q = is_gas ? qg[i] : qd[i - ng];
    const Vec3 s = disp[i] - mean_disp;
    p.pos[i] = q - lattice_centre + s;
    u_pec[i] = a * rep.hubble * rep.growth_rate * s;
    if (is_gas) {
      p.internal_energy[i] = u0;
      p.density[i] = fb * rho_mean;
      p.smoothing_length[i] = 0.5 * std::cbrt(3 * 64 * cell_volume_gas / (4 * M_PI));
    }
  }
  rep.sphere_mass = p.total_mass();
  return u_pec;
}

/// Stage 3: the solid-body rotation that gives the whole sphere (physical frame, Hubble
/// flow included) the spin CDM:lambda; sets GADGET's velocity variable u / sqrt(a).
void spin_up(const Parameters& prm, const CdmSettings& c, std::vector<Vec3>& u_pec, CdmReport& rep, ParticleStore& p) {
  const double a = c.a, h = c.h;
  ParticleStore phys = p;
  for (size_t i = 0; i < p.size(); ++i) {
    phys.pos[i] = a * p.pos[i];
    phys.vel[i] = rep.hubble * phys.pos[i] + u_pec[i];
  }
  const double eg = prm.real("CDM", "softening_gas") * h, ed = prm.real("CDM", "softening_dm") * h;
  const double lambda = prm.real("CDM", "lambda");
  const SolidBodySpin spin = solid_body_spin(phys, lambda, c.units.G, eg, ed);
  rep.omega = spin.omega;
  rep.lambda = spin.lambda;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec3 rot = rep.omega * Vec3(0, 0, 1).cross(phys.pos[i]);
    u_pec[i] += rot;
    p.vel[i] = u_pec[i] / std::sqrt(a);  // GADGET's velocity variable
  }
}

}  // namespace

Snapshot cdm_make(const Parameters& prm, CdmReport& rep) {
  const CdmSettings c = CdmSettings::from(prm);
  const PowerSpectrum P = spectrum_from_params(prm, "CDM");
  LinearField field(c.grid, c.box, P, static_cast<unsigned long>(prm.integer("CDM", "seed")));
  constrain(prm, c, P, field, rep);
  const Background bg(c.cosmo, hubble_100_internal(c.units));
  rep.growth = bg.growth(c.a);
  rep.growth_rate = bg.growth_rate(c.a);
  rep.hubble = bg.hubble(c.a);
  rep.radius = c.R;
  rep.mean_density = c.rho_mean;
  Snapshot snap;
  std::vector<Vec3> u_pec = zeldovich_particles(prm, c, field, rep, snap);
  spin_up(prm, c, u_pec, rep, snap.particles);
  snap.header.time = c.a;
  snap.header.redshift = c.z;
  snap.header.comoving = true;
  snap.header.has_cosmology = true;
  snap.header.cosmology = c.cosmo;
  snap.header.units = c.units;
  log::info(log::format(
      "CDM sphere: %zu gas + %zu DM, R = %g Mpc (comoving), M = %.4g Msun, z = %g; sigma_TH(R_f = %.3f Mpc) = %.4f "
      "(grid %.4f) at z = 0; centre filtered delta %.4f -> %.4f (nu = %.3f); D = %.5f, f = %.4f; omega = %.4g km/s/kpc, "
      "lambda = %.4f",
      c.ng, c.nd, prm.real("CDM", "radius"), rep.sphere_mass * c.units.mass_g / constants::solar_mass_g / c.h, c.z,
      rep.filter_radius / c.h, rep.sigma_filter, rep.sigma_filter_grid, rep.filtered_before, rep.filtered_after,
      rep.filtered_after / rep.sigma_filter, rep.growth, rep.growth_rate, rep.omega * c.h, rep.lambda));
  return snap;
}

}  // namespace protogal
