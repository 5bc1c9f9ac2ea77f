#include "galaxy.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "error.hpp"
#include "hdf5_util.hpp"
#include "log.hpp"
#include "units.hpp"

namespace protogal {

Vec3 shrinking_sphere_centre(const ParticleStore& p, Vec3 c, double radius, double factor, size_t min_particles) {
  std::vector<uint32_t> inside(p.size());
  std::iota(inside.begin(), inside.end(), 0u);
  while (true) {
    std::vector<uint32_t> kept;
    double m = 0;
    Vec3 mx = Vec3::Zero();
    for (uint32_t i : inside)
      if ((p.pos[i] - c).squaredNorm() < radius * radius) {
        kept.push_back(i);
        m += p.mass[i];
        mx += p.mass[i] * p.pos[i];
      }
    if (kept.size() < min_particles || m <= 0) return c;
    c = mx / m;
    inside.swap(kept);
    radius *= factor;
  }
}

void declare_centre_params(Parameters& p, const std::string& section) {
  p.declare({.section = section, .key = "centre", .type = ParamType::string, .default_value = "shrinking",
             .doc = "shrinking: shrinking spheres from the centre of mass; given: centre_x, centre_y, centre_z; "
                    "fof: the centre of mass of the largest group in " + section + ":catalogue",
             .choices = {"shrinking", "given", "fof"}});
  p.declare({.section = section, .key = "catalogue", .type = ParamType::string, .default_value = "",
             .doc = "a GADGET-style group catalogue (protogal-fof's fof_tab_NNNN.hdf5) for " + section + ":centre fof"});
  for (const char* k : {"centre_x", "centre_y", "centre_z"})
    p.declare({.section = section, .key = k, .type = ParamType::real, .default_value = "0",
               .unit = "internal length", .doc = "the centre when " + section + ":centre is given"});
}

Vec3 centre_from_params(const Parameters& p, const std::string& section, const ParticleStore& particles) {
  const Vec3 given(p.real(section, "centre_x"), p.real(section, "centre_y"), p.real(section, "centre_z"));
  if (p.string(section, "centre") == "given") return given;
  if (p.string(section, "centre") == "fof") {
    const std::string path = p.string(section, "catalogue");
    if (path.empty()) throw InputError(section + ":centre is fof but " + section + ":catalogue names no catalogue");
    h5::Handle f = h5::open_file(path);
    h5::Handle g = h5::open_group(f.get(), "Group", path);
    const size_t n = h5::dataset_shape(g.get(), "GroupPos", "'" + path + "' /Group").rows;
    if (n == 0) throw InputError("'" + path + "': the catalogue holds no groups, so it has no largest one");
    const auto pos = h5::read_doubles(g.get(), "GroupPos", n, 3, "'" + path + "' /Group");
    return Vec3(pos[0], pos[1], pos[2]);  // groups are sorted by decreasing length
  }
  return shrinking_sphere_centre(particles);
}

Vec3 shrinking_sphere_centre(const ParticleStore& p) {
  // Far-flung particles (a damaged or foreign file: 1e306, NaN) must not drag the first
  // sphere's centre of mass away, nor overflow it: the first sphere holds the particles
  // within 1000 median distances of the coordinate-wise median, the rest are named.
  std::vector<uint32_t> finite;
  for (uint32_t i = 0; i < p.size(); ++i)
    if (p.pos[i].allFinite()) finite.push_back(i);
  if (finite.empty()) throw InputError("no particles with finite positions to find a centre in");
  Vec3 median;
  std::vector<double> x(finite.size());
  for (int k = 0; k < 3; ++k) {
    for (size_t j = 0; j < finite.size(); ++j) x[j] = p.pos[finite[j]][k];
    std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
    median[k] = x[x.size() / 2];
  }
  for (size_t j = 0; j < finite.size(); ++j) x[j] = (p.pos[finite[j]] - median).lpNorm<Eigen::Infinity>();
  std::vector<double> d = x;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  const double reach = 1e3 * d[d.size() / 2];
  double m = 0, rmax = 0;
  Vec3 start = Vec3::Zero();
  for (size_t j = 0; j < finite.size(); ++j) {
    if (!(x[j] <= reach)) continue;
    const uint32_t i = finite[j];
    m += p.mass[i];
    start += p.mass[i] * p.pos[i];
  }
  if (!(m > 0)) throw InputError("no particles with positive mass to find a centre in");
  start /= m;
  size_t far = p.size() - finite.size();
  for (size_t j = 0; j < finite.size(); ++j) {
    if (x[j] <= reach) rmax = std::max(rmax, (p.pos[finite[j]] - start).norm());
    else ++far;
  }
  if (far > 0)
    log::warn(log::format("%zu particle(s) farther than %.3g length units from the median position (or not finite) "
                          "are left out of the shrinking-sphere centre", far, reach));
  return shrinking_sphere_centre(p, start, rmax * 1.0001);
}

std::vector<RotationBin> rotation_curve(const ParticleStore& p, const Vec3& centre, double r_min, double r_max,
                                        int bins, bool logarithmic, double G) {
  if (!(r_max > r_min) || r_min < 0 || (logarithmic && r_min <= 0) || bins < 1)
    throw InputError("rotation curve: need 0 < r_min < r_max (0 <= r_min for linear bins) and bins >= 1");
  std::vector<std::pair<double, uint32_t>> r(p.size());
  for (uint32_t i = 0; i < p.size(); ++i) r[i] = {(p.pos[i] - centre).norm(), i};
  std::sort(r.begin(), r.end());
  std::vector<RotationBin> out;
  size_t k = 0;
  double mg = 0, md = 0;
  for (int b = 1; b <= bins; ++b) {
    const double edge = logarithmic ? r_min * std::pow(r_max / r_min, double(b) / bins)
                                    : r_min + (r_max - r_min) * double(b) / bins;
    for (; k < r.size() && r[k].first < edge; ++k) (p.type[r[k].second] == type_gas ? mg : md) += p.mass[r[k].second];
    RotationBin bin{edge, mg + md, mg, md, 0, 0, 0};
    bin.vc_all = std::sqrt(G * bin.m_all / edge);
    bin.vc_gas = std::sqrt(G * mg / edge);
    bin.vc_dm = std::sqrt(G * md / edge);
    out.push_back(bin);
  }
  return out;
}

HotGas hot_gas(const ParticleStore& p, const CoolingTable& table, double u_to_cgs, double T_threshold,
               const Vec3& centre, double radius, const std::vector<double>* electron_abundance) {
  HotGas h;
  const double X = table.hydrogen_fraction(), gamma = table.gamma();
  for (size_t i = 0; i < p.count(type_gas); ++i) {
    if (radius > 0 && (p.pos[i] - centre).squaredNorm() >= radius * radius) continue;
    h.gas_mass += p.mass[i];
    const double u = p.internal_energy[i] * u_to_cgs;
    double T;
    if (electron_abundance) {
      const double mu = 4 / (1 + 3 * X + 4 * X * (*electron_abundance)[i]);
      T = (gamma - 1) * mu * constants::proton_mass_g * u / constants::boltzmann_erg_K;
    } else {
      T = table.temperature(u);
    }
    if (T > T_threshold) h.hot_mass += p.mass[i];
  }
  return h;
}

void rotcurve_declare_params(Parameters& prm) {
  declare_centre_params(prm, "Rotcurve");
  prm.declare({.section = "Rotcurve", .key = "rmin", .type = ParamType::real, .default_value = "0.5",
               .unit = "kpc (physical)", .doc = "innermost radius (log bins) or 0 (linear bins)", .min = 0.0});
  prm.declare({.section = "Rotcurve", .key = "rmax", .type = ParamType::real, .default_value = "50",
               .unit = "kpc (physical)", .doc = "outermost radius", .min = 1e-300});
  prm.declare({.section = "Rotcurve", .key = "bins", .type = ParamType::integer, .default_value = "40",
               .doc = "number of radii", .min = 1.0, .max = 100000.0});
  prm.declare({.section = "Rotcurve", .key = "spacing", .type = ParamType::string, .default_value = "log",
               .doc = "log or linear radii", .choices = {"log", "linear"}});
}

void hotgas_declare_params(Parameters& prm) {
  prm.declare({.section = "Hotgas", .key = "T_threshold", .type = ParamType::real, .default_value = "3e4",
               .unit = "K", .doc = "gas hotter than this counts as hot (the paper: 3e4 K)", .min = 0.0});
  prm.declare({.section = "Hotgas", .key = "radius", .type = ParamType::real, .default_value = "0",
               .unit = "internal length", .doc = "only gas within this radius of the centre (0: all gas)", .min = 0.0});
  for (const char* k : {"centre_x", "centre_y", "centre_z"})
    prm.declare({.section = "Hotgas", .key = k, .type = ParamType::real, .default_value = "0",
                 .unit = "internal length", .doc = "centre for Hotgas:radius"});
  prm.declare({.section = "Hotgas", .key = "hydrogen_fraction", .type = ParamType::real, .default_value = "0.76",
               .doc = "X of the primordial ionisation-equilibrium mu(T)", .min = 0.5, .max = 1.0});
  prm.declare({.section = "Hotgas", .key = "table", .type = ParamType::string, .default_value = "",
               .doc = "a Sutherland & Dopita table for mu(T) instead of the primordial one: a file or a name from "
                      "data/sd93 such as m-10 (the simulation's Cooling:table)"});
  prm.declare({.section = "Hotgas", .key = "gamma", .type = ParamType::real, .default_value = "1.6666666666666667",
               .doc = "adiabatic index in T = (gamma - 1) mu m_p u / k (the simulation's Hydro:gamma)",
               .min = 1.0001, .max = 10.0});
}

}  // namespace protogal
