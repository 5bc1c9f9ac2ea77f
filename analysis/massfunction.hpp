// Halo mass functions (docs/physics.md#mass-function): the linear mass variance sigma(M) of
// a power spectrum, the fits of Sheth & Tormen (1999) and Warren et al. (2006, calibrated on
// FoF b = 0.2), and the measured dn/dln M of a group catalogue (ours or GADGET-4's fof_tab)
// with Poisson errors, binned in log M, against both fits.
// Units: M in Msun/h, lengths in Mpc/h (comoving), dn/dln M in (h/Mpc)^3.
#pragma once
#include <string>
#include <vector>

#include "cosmology.hpp"
#include "csv.hpp"
#include "params.hpp"
#include "power_spectrum.hpp"

namespace protogal {

enum class MassFunctionFit { sheth_tormen, warren };

/// f(sigma) of a fit: dn/dln M = f(sigma) rho_mean / M dln(1/sigma)/dln M.
double mass_function_multiplicity(MassFunctionFit fit, double sigma);

/// Mean matter density Omega0 rho_crit in (Msun/h) / (Mpc/h)^3.
double mean_matter_density(const Cosmology& c);

/// sigma(M) of the linear field at z = 0 (top hat of the radius holding M at the mean
/// density) and the fits' dn/dln M at a redshift, through the growth factor D(a).
class HaloMassFunction {
 public:
  HaloMassFunction(PowerSpectrum spectrum, const Cosmology& cosmology);
  double radius(double M) const;  ///< Mpc/h
  double sigma(double M, double a = 1) const;
  /// dln(1/sigma)/dln M (independent of a).
  double slope(double M) const;
  double dn_dlnM(MassFunctionFit fit, double M, double a = 1) const;
  /// The mean of dn/dln M over [M_lo, M_hi] in ln M (what a bin of that width counts).
  double bin_mean(MassFunctionFit fit, double M_lo, double M_hi, double a = 1) const;
  double mean_density() const { return rho_mean_; }

 private:
  PowerSpectrum spectrum_;
  Background background_;
  double rho_mean_;
};

/// Halo masses of a catalogue, converted to Msun/h, with what the table needs of its header.
struct HaloCatalogue {
  std::vector<double> mass;      ///< Msun/h
  std::vector<uint64_t> length;  ///< particles
  double box = 0;                ///< comoving Mpc/h
  double redshift = 0;
  Cosmology cosmology;
  std::string source;
};

/// Reads Group/GroupMass and Group/GroupLen of a GADGET-style fof_tab file (protogal-fof's
/// or GADGET-4's); InputError naming the file and what is missing or not periodic.
HaloCatalogue read_halo_catalogue(const std::string& path);

void massfunction_declare_params(Parameters& p);
/// The binned mass function of `cat` against both fits, with the spectrum and cosmology of
/// the MassFunction section (whose Omega0 and HubbleParam must be the catalogue's).
CsvTable mass_function_table(const Parameters& prm, const HaloCatalogue& cat);

}  // namespace protogal
