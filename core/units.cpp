#include "units.hpp"

namespace protogal {

void units_declare_params(Parameters& p) {
  p.declare({.section = "Units", .key = "UnitLength_in_cm", .type = ParamType::real,
             .default_value = "3.085678e21", .unit = "cm",
             .doc = "internal length unit (GADGET default: 1 kpc/h)", .min = 1e-300});
  p.declare({.section = "Units", .key = "UnitMass_in_g", .type = ParamType::real,
             .default_value = "1.989e43", .unit = "g",
             .doc = "internal mass unit (GADGET default: 1e10 Msun/h)", .min = 1e-300});
  p.declare({.section = "Units", .key = "UnitVelocity_in_cm_per_s", .type = ParamType::real,
             .default_value = "1e5", .unit = "cm/s",
             .doc = "internal velocity unit (GADGET default: 1 km/s)", .min = 1e-300});
  p.declare({.section = "Units", .key = "GravityConstantInternal", .type = ParamType::real,
             .default_value = "0", .unit = "internal",
             .doc = "G in internal units; 0 derives it from the three units above", .min = 0.0});
}

UnitSystem units_from_params(const Parameters& p) {
  UnitSystem u;
  u.length_cm = p.real("Units", "UnitLength_in_cm");
  u.mass_g = p.real("Units", "UnitMass_in_g");
  u.velocity_cm_per_s = p.real("Units", "UnitVelocity_in_cm_per_s");
  const double g = p.real("Units", "GravityConstantInternal");
  u.G = g > 0 ? g : u.G_from_units();
  return u;
}

}  // namespace protogal
