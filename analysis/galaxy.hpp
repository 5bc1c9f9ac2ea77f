// Questions asked of a galaxy snapshot: where its centre is (shrinking spheres), its
// circular-velocity curve V_c = (G M(<r)/r)^1/2 by species, and its hot-gas fraction with
// temperatures from the simulator's own cooling function (mu in ionisation equilibrium).
#pragma once
#include <string>
#include <vector>

#include "cooling_table.hpp"
#include "params.hpp"
#include "snapshot.hpp"

namespace protogal {

/// Shrinking-sphere centre (Power et al. 2003): start from the centre of mass within
/// `radius` of `start`, shrink the sphere by `factor` about the new centre of mass until
/// fewer than `min_particles` remain.
Vec3 shrinking_sphere_centre(const ParticleStore& p, Vec3 start, double radius, double factor = 0.9,
                             size_t min_particles = 100);
/// The same, started from the centre of mass with a radius holding every particle, except
/// those (named in a warning) beyond 1000 median distances of the median position or not
/// finite: a far-flung particle neither drags the start away nor overflows it.
Vec3 shrinking_sphere_centre(const ParticleStore& p);

/// Declares SECTION:centre (shrinking | given) and SECTION:centre_x, _y, _z, the one way the
/// analysis tools take a centre.
void declare_centre_params(Parameters& p, const std::string& section);
/// The centre those parameters ask for: given, the largest FoF group's, or shrinking spheres.
Vec3 centre_from_params(const Parameters& p, const std::string& section, const ParticleStore& particles);

/// The Rotcurve section of protogal-rotcurve (the centre's keys included).
void rotcurve_declare_params(Parameters& p);
/// The Hotgas section of protogal-hotgas.
void hotgas_declare_params(Parameters& p);

struct RotationBin {
  double r;  ///< outer radius of the bin
  double m_all, m_gas, m_dm;     ///< enclosed masses (dm: every non-gas type)
  double vc_all, vc_gas, vc_dm;  ///< (G M(<r)/r)^1/2
};

/// Circular-velocity curve at `bins` radii from r_min to r_max (log or linear spacing).
std::vector<RotationBin> rotation_curve(const ParticleStore& p, const Vec3& centre, double r_min, double r_max,
                                        int bins, bool logarithmic, double G);

struct HotGas {
  double gas_mass = 0, hot_mass = 0;
  double fraction() const { return gas_mass > 0 ? hot_mass / gas_mass : 0.0; }
};

/// Gas mass and the part of it hotter than T_threshold [K], within `radius` of `centre`
/// (radius <= 0: all gas). T from u through `table` (cgs; mu in ionisation equilibrium);
/// `u_to_cgs` converts u. When `electron_abundance` (n_e/n_H per gas particle, as another
/// code wrote it) is given, mu = 4 / (1 + 3X + 4X x_e) with the table's X instead (GADGET's rule).
HotGas hot_gas(const ParticleStore& p, const CoolingTable& table, double u_to_cgs, double T_threshold,
               const Vec3& centre, double radius, const std::vector<double>* electron_abundance = nullptr);

}  // namespace protogal
