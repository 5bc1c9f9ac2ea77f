// The homogeneous background of a Friedmann model with matter, curvature and a
// cosmological constant (no radiation): expansion rate, linear growth and the integrals
// that turn steps in ln a into the drift and kick factors of comoving integration.
//
// Internal units follow GADGET's h-scaled convention (lengths in UnitLength/h, masses in
// UnitMass/h, times in UnitTime/h), so H0 = 100 km/s/Mpc expressed in internal units
// does not depend on h (0.1 in GADGET's default kpc/h, 1e10 Msun/h, km/s units).
#pragma once
#include "units.hpp"

namespace protogal {

struct Cosmology {
  double omega0 = 0;        ///< matter density parameter today
  double omega_lambda = 0;
  double omega_baryon = 0;
  double hubble_param = 1;  ///< h = H0 / (100 km/s/Mpc)
};

/// 100 km/s/Mpc in internal units of the h-scaled system `u`.
double hubble_100_internal(const UnitSystem& u);

class Background {
 public:
  /// `H0` is the Hubble constant in internal units (hubble_100_internal(u) for GADGET units).
  Background(const Cosmology& c, double H0);

  const Cosmology& cosmology() const { return c_; }
  double H0() const { return H0_; }
  /// H(a) / H0 = sqrt(Omega0 a^-3 + Omega_k a^-2 + Omega_Lambda).
  double E(double a) const;
  double hubble(double a) const { return H0_ * E(a); }
  /// Linear growth factor, normalised to D(1) = 1 (Heath 1977 integral, GSL quadrature).
  double growth(double a) const;
  /// f = dln D / dln a.
  double growth_rate(double a) const;
  /// Cosmic time since the big bang, internal units.
  double cosmic_time(double a) const;
  /// Mean comoving matter density Omega0 * 3 H0^2 / (8 pi G), internal units.
  double mean_matter_density(double G) const;

  /// The integrals over ln a from ln_a0 to ln_a1 (either order) of dt/a^2 (drift),
  /// dt/a (gravitational kick) and dt (hydrodynamic kick, and cooling), with dt = dln a / H.
  double drift_factor(double ln_a0, double ln_a1) const;
  double gravity_kick_factor(double ln_a0, double ln_a1) const;
  double hydro_kick_factor(double ln_a0, double ln_a1) const;

 private:
  double unnormalised_growth(double a) const;
  double integrate_ln_a(double ln_a0, double ln_a1, int a_power) const;

  Cosmology c_;
  double H0_;
  double omega_k_;
  double growth_today_;
};

}  // namespace protogal
