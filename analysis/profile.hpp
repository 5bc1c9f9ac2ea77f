// Radial profiles of the gas about a centre (paper Fig. 4), the 1-D PPM reference of the
// Evrard collapse (Steinmetz & Mueller 1993; docs/physics.md#evrard-reference), and SPH sampling errors
// (paper Tables 2-3).
#pragma once
#include <string>
#include <vector>

#include "csv.hpp"
#include "params.hpp"
#include "snapshot.hpp"

namespace protogal {

/// The Profile section of protogal-profile (shells, centre, the 1-D reference).
void profile_declare_params(Parameters& p);
/// The Sampling section of protogal-sampling.
void sampling_declare_params(Parameters& p);

struct ProfileBin {
  double r_lo, r_hi, r;  ///< bin edges and mass-weighted mean radius
  size_t n = 0;
  double density = 0, pressure = 0, internal_energy = 0, radial_velocity = 0, mach = 0;
};

/// Mass-weighted gas profiles in `bins` logarithmic shells from r_min to r_max about
/// `centre`, using the snapshot's SPH Density and InternalEnergy (ideal gas, gamma).
std::vector<ProfileBin> gas_radial_profile(const Snapshot& s, const Vec3& centre, double r_min, double r_max,
                                           int bins, double gamma);

/// The 1-D reference profile: radius, density, pressure, radial velocity (G = M = R = 1).
struct ReferenceProfile {
  std::vector<double> r, density, pressure, velocity;
  double density_at(double radius) const;  ///< log-log interpolation
};

/// Reads GADGET-4's `ppm1oaf` file (header line, then index r[cm] rho P v[cm/s]) and
/// converts it to G = M = R = 1 units: r / 1.257607e11, P 1e-16 / e, v 1e-8 / sqrt(e) with
/// e = 0.1054811 (without GADGET-4's extra /1.05, which breaks energy conservation:
/// docs/physics.md#evrard-reference).
ReferenceProfile read_ppm_reference(const std::string& path);

/// The reference solution itself (read from `path`) as a table of r, rho, P, u, v_r and
/// the Mach number, for plots.
CsvTable reference_table(const ReferenceProfile& ref, const std::string& path, double gamma);

/// Mean |log10(rho_i / rho_ref(r_i))| over the gas particles with r_min < r < r_max.
double mean_log_density_deviation(const Snapshot& s, const Vec3& centre, const ReferenceProfile& ref,
                                  double r_min, double r_max);

struct SamplingStats {
  size_t n = 0;
  double mean = 0, sd = 0, min = 0, max = 0;
};
struct SamplingErrors {
  SamplingStats unity;     ///< sum_j (m_j / rho_j) W_ij(h_i): 1 for perfect sampling
  SamplingStats gradient;  ///< h_i |sum_j (m_j / rho_j) grad W_ij(h_i)|: 0 for perfect sampling
};

/// SPH sampling errors of the gas particles within r_max of `centre`, with densities and
/// smoothing lengths solved afresh for N_ngb neighbours (the simulator's own solver).
SamplingErrors sph_sampling_errors(const Snapshot& s, const Vec3& centre, double r_max, double neighbours);

}  // namespace protogal
