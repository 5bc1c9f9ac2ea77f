#include "cooling.hpp"

#include <cmath>

#include "data_files.hpp"
#include "error.hpp"

namespace protogal {

void Cooling::declare(Parameters& p) {
  p.declare({.section = "Cooling", .key = "model", .type = ParamType::string, .default_value = "none",
             .doc = "none; primordial (KWH96 H/He in CIE, built in); table (a Sutherland & Dopita 1993 CIE file, "
                    "Cooling:table; the paper used m-10.cie, 0.1 solar)",
             .choices = {"none", "primordial", "table"}});
  p.declare({.section = "Cooling", .key = "table", .type = ParamType::string, .default_value = "m-10",
             .doc = "Sutherland & Dopita CIE table for Cooling:model table: a file, or a name from data/sd93 "
                    "(mzero, m-30, m-20, m-15, m-10, m-05, m-00, m+05; m-10 is the paper's 0.1 solar)"});
  p.declare({.section = "Cooling", .key = "hydrogen_fraction", .type = ParamType::real, .default_value = "0.76",
             .doc = "hydrogen mass fraction X of the primordial model", .min = 0.5, .max = 1.0});
  p.declare({.section = "Cooling", .key = "timestep_factor", .type = ParamType::real, .default_value = "0",
             .doc = "limit gas steps to this times the cooling time (0: off; the integration is exact for any step)",
             .min = 0.0});
  p.declare({.section = "Cooling", .key = "compton", .type = ParamType::boolean, .default_value = "false",
             .doc = "comoving runs: add Compton cooling and heating off the CMB, 5.65e-36 n_e (T - 2.7255 (1+z)) (1+z)^4 "
                    "erg cm^-3 s^-1 (KWH96 as written by GADGET)"});
  p.declare({.section = "Cooling", .key = "T_floor", .type = ParamType::real, .default_value = "10", .unit = "K",
             .doc = "temperature floor; below the table's lowest temperature there is no cooling anyway", .min = 0.0});
}

Cooling::Cooling(const Parameters& p, const UnitSystem& units, double gamma) {
  const std::string model = p.string("Cooling", "model");
  u_unit_ = units.specific_energy_cgs();
  rho_unit_ = units.density_g_per_cm3();
  t_unit_ = units.time_s();
  if (model == "table") {
    const std::string name = p.string("Cooling", "table");
    const std::string path = resolve_data_file(name, kCoolingTables, "Cooling:table");
    table_ = CoolingTable::sutherland_dopita(path);
    description_ = "Sutherland & Dopita (1993) CIE table " + (name == path ? path : name + " (" + path + ")");
  } else {
    // Without cooling the primordial table still gives temperatures (merging, analysis).
    table_ = CoolingTable::primordial(p.real("Cooling", "hydrogen_fraction"));
    if (model == "primordial") description_ = "primordial H/He in CIE (Katz, Weinberg & Hernquist 1996 rates)";
  }
  table_.set_gamma(gamma);
  enabled_ = model != "none";
  u_floor_ = table_.internal_energy(p.real("Cooling", "T_floor")) / u_unit_;
  timestep_factor_ = p.real("Cooling", "timestep_factor");
  compton_ = enabled_ && p.boolean("Cooling", "compton");
  if (compton_) description_ += ", with Compton cooling off the CMB";
}

double Cooling::cooling_time(double u, double rho, const Frame& frame) const {
  if (!enabled_) return HUGE_VAL;
  double t = table_.cooling_time(u * u_unit_, rho * rho_unit_);
  const double redshift = frame.redshift();
  if (compton_ && redshift >= 0) {
    // e-folding time of the Compton relaxation, combined with the collisional one as rates add.
    const double uc = u * u_unit_, relaxed = table_.compton_relax(uc, 1.0, redshift);
    const double rate = std::fabs(uc - relaxed) / std::max(uc, 1e-300);  // per second, for small rates
    if (rate > 0) t = 1 / (1 / t + rate);
  }
  return t / t_unit_;
}

double Cooling::kick(double u, double rho, double dt, double dudt_hydro, const Frame& frame) const {
  return table_.integrate_internal({u_unit_, rho_unit_, t_unit_}, u, rho, dt, dudt_hydro, u_floor_,
                                   compton_ ? frame.redshift() : -1.0);
}

double Cooling::temperature(double u) const { return table_.temperature(u * u_unit_); }

}  // namespace protogal
