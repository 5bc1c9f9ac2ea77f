// Physical constants (cgs) and the internal unit system.
//
// As in GADGET, the internal system is declared by its length, mass and velocity in cgs;
// time and derived units follow. G in internal units is derived from them, or set
// explicitly (GravityConstantInternal = 1 for the N-body test problems of the paper).
#pragma once
#include "params.hpp"

namespace protogal {

namespace constants {
inline constexpr double G_cgs = 6.67430e-8;            ///< cm^3 g^-1 s^-2 (CODATA 2018)
inline constexpr double proton_mass_g = 1.67262192e-24;
inline constexpr double boltzmann_erg_K = 1.380649e-16;
inline constexpr double solar_mass_g = 1.98847e33;     ///< IAU nominal GM / G
inline constexpr double kpc_cm = 3.0856775814913673e21;
inline constexpr double Mpc_cm = 3.0856775814913673e24;
inline constexpr double year_s = 3.15576e7;            ///< Julian year
}  // namespace constants

struct UnitSystem {
  double length_cm = 3.085678e21;      ///< GADGET default: 1 kpc/h
  double mass_g = 1.989e43;            ///< GADGET default: 1e10 Msun/h
  double velocity_cm_per_s = 1.0e5;    ///< GADGET default: 1 km/s
  double G = 0;                        ///< gravitational constant in internal units

  double time_s() const { return length_cm / velocity_cm_per_s; }
  double density_g_per_cm3() const { return mass_g / (length_cm * length_cm * length_cm); }
  double specific_energy_cgs() const { return velocity_cm_per_s * velocity_cm_per_s; }
  /// G implied by the unit choice alone.
  double G_from_units() const {
    return constants::G_cgs * mass_g * time_s() * time_s() / (length_cm * length_cm * length_cm);
  }
};

/// Declares the Units section (UnitLength_in_cm, UnitMass_in_g, UnitVelocity_in_cm_per_s,
/// GravityConstantInternal) with GADGET's defaults.
void units_declare_params(Parameters& p);
UnitSystem units_from_params(const Parameters& p);

}  // namespace protogal
