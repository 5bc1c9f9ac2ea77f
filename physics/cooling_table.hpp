// Radiative cooling of gas in collisional ionisation equilibrium (CIE).
//
// One tabulated representation serves every cooling function: nodes in log T holding
// Lambda_net / n_H^2 [erg cm^3 s^-1] and the mean molecular weight mu(T). It is filled
// either from the Katz, Weinberg & Hernquist (1996, ApJS 105, 19) primordial H/He rates
// (no UV background; docs/physics.md#cooling) or from a Sutherland & Dopita (1993) CIE table read
// by path (docs/physics.md#cooling). Between nodes Lambda is a power law in the specific internal
// energy u, which makes isochoric cooling exactly integrable (Townsend 2009, ApJS 181,
// 391): the step is exact for any length, so it stays stable and accurate for steps far
// longer than the cooling time. All quantities here are cgs.
#pragma once
#include <string>
#include <vector>

namespace protogal {

/// Equilibrium abundances per hydrogen nucleus (no UV background), KWH96 eqs. 33-38.
struct CieAbundances {
  double n_e, n_H0, n_Hp, n_He0, n_Hep, n_Hepp;
};
/// y = n_He / n_H = Y / (4 (1 - Y)); X = 0.76 gives 0.0789.
CieAbundances kwh_abundances(double T, double y_He);
/// Lambda_net / n_H^2 [erg cm^3 s^-1] of primordial gas in CIE from the KWH96 processes
/// (collisional excitation, ionisation, recombination, dielectronic recombination,
/// free-free; the He0 triplet left out, as in GADGET). Compton cooling scales with n_e, not
/// n_H^2, so it is no part of this table (CoolingTable::compton_relax adds it in comoving runs).
double kwh_cooling_rate(double T, double y_He);

/// cgs per internal unit of specific energy, density and time: a run's units for the table.
struct CgsPerInternal {
  double specific_energy = 1, density = 1, time = 1;
};

class CoolingTable {
 public:
  /// The KWH96 primordial function, sampled at 0.01 dex from 10^4 to 10^9 K.
  static CoolingTable primordial(double hydrogen_fraction = 0.76);
  /// A Sutherland & Dopita (1993) CIE file (columns: log T, ne, nH, nt, log Lambda_net, ...,
  /// rho24, Ci, mubar). Throws InputError naming the file and line when it does not parse.
  static CoolingTable sutherland_dopita(const std::string& path);

  const std::vector<double>& log_T() const { return logT_; }
  const std::vector<double>& log_lambda() const { return logL_; }
  double hydrogen_fraction() const { return X_; }
  double T_min() const { return T_.front(); }

  /// Lambda_net / n_H^2 at temperature T (interpolated as used by the integrator; 0 below the table).
  double lambda(double T) const;
  /// The same as a function of u [erg/g]: a power law in u between the nodes.
  double lambda_of_u(double u) const;
  double mean_molecular_weight(double T) const;
  /// n_e / n_H in CIE at T (0 below the table).
  double electron_fraction(double T) const;
  /// u after dt [s] of Compton cooling (or heating) off the CMB at redshift z alone.
  double compton_relax(double u, double dt, double redshift) const;
  /// T from u [erg/g] with mu(T) in equilibrium (solved by Newton's method in log T on the
  /// node's segment, where mu is linear in log T; gamma = 5/3 unless set).
  double temperature(double u) const;
  double internal_energy(double T) const;

  /// du/dt from cooling alone at density rho [g cm^-3] and u [erg/g].
  double cooling_rate(double u, double rho) const;
  /// The characteristic cooling time u / |du/dt| [s].
  double cooling_time(double u, double rho) const;
  /// Evolves u over dt [s] at fixed density with radiative cooling exactly (for the
  /// piecewise power law) and a constant external du/dt (hydrodynamics), split as
  /// half-heating, exact cooling, half-heating. Never below `u_floor`, never NaN.
  /// `compton_redshift` >= 0 adds Compton exchange with the CMB at that redshift (after the
  /// collisional step, operator split).
  double integrate(double u, double rho, double dt, double dudt_external, double u_floor,
                   double compton_redshift = -1) const;
  /// integrate() with every argument and the result in a run's internal units. (Here, not in
  /// the caller: the conversion and the integration compile together, as the simulator's
  /// results have always been computed.)
  double integrate_internal(const CgsPerInternal& cgs, double u, double rho, double dt, double dudt_external,
                            double u_floor, double compton_redshift) const;

  void set_gamma(double gamma);
  double gamma() const { return gamma_; }

 private:
  void finish();  // builds the u nodes, power-law exponents and the time-evolution function
  size_t segment(double u) const;
  double interpolate_in_log_T(const std::vector<double>& y, double T) const;
  double tef(double u) const;       // Y(u) = int_u^{u_top} du' / Lambda(u')
  double tef_inverse(double y) const;

  double X_ = 0.76, gamma_ = 5.0 / 3.0;
  std::vector<double> logT_, logL_, T_, L_, mu_, xe_;
  std::vector<double> u_, ln_u_, alpha_, Y_;  // u and ln u at the nodes, exponents of Lambda in u, Y at the nodes
};

}  // namespace protogal
