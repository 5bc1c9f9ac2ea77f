#include "profile.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>

#include "error.hpp"
#include "sph_density.hpp"
#include "kernel.hpp"

namespace protogal {

std::vector<ProfileBin> gas_radial_profile(const Snapshot& s, const Vec3& centre, double r_min, double r_max,
                                           int bins, double gamma) {
  const ParticleStore& p = s.particles;
  const size_t ng = p.count(type_gas);
  if (ng == 0) throw InputError("radial profile: the snapshot has no gas particles");
  std::vector<ProfileBin> out(bins);
  std::vector<double> mass(bins, 0.0);
  const double lr0 = std::log(r_min), dl = (std::log(r_max) - lr0) / bins;
  for (int b = 0; b < bins; ++b) {
    out[b].r_lo = std::exp(lr0 + b * dl);
    out[b].r_hi = std::exp(lr0 + (b + 1) * dl);
  }
  for (size_t i = 0; i < ng; ++i) {
    const Vec3 d = p.pos[i] - centre;
    const double r = d.norm();
    if (r <= r_min || r >= r_max) continue;
    const int b = std::min(bins - 1, static_cast<int>((std::log(r) - lr0) / dl));
    const double m = p.mass[i], u = p.internal_energy[i], rho = p.density[i];
    const double vr = r > 0 ? p.vel[i].dot(d) / r : 0.0;
    const double c = ideal_gas_sound_speed(gamma * (gamma - 1), u);
    ProfileBin& bin = out[b];
    bin.n++;
    mass[b] += m;
    bin.r += m * r;
    bin.density += m * rho;
    bin.pressure += m * (gamma - 1) * rho * u;
    bin.internal_energy += m * u;
    bin.radial_velocity += m * vr;
    bin.mach += m * (c > 0 ? std::fabs(vr) / c : 0.0);
  }
  for (int b = 0; b < bins; ++b) {
    if (mass[b] <= 0) continue;
    for (double* q : {&out[b].r, &out[b].density, &out[b].pressure, &out[b].internal_energy, &out[b].radial_velocity,
                      &out[b].mach})
      *q /= mass[b];
  }
  return out;
}

double ReferenceProfile::density_at(double radius) const {
  if (r.empty()) return 0;
  if (radius <= r.front()) return density.front();
  if (radius >= r.back()) return density.back();
  const size_t k = static_cast<size_t>(std::upper_bound(r.begin(), r.end(), radius) - r.begin());
  const double t = std::log(radius / r[k - 1]) / std::log(r[k] / r[k - 1]);
  return std::exp((1 - t) * std::log(density[k - 1]) + t * std::log(density[k]));
}

ReferenceProfile read_ppm_reference(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot read reference profile '" + path + "'");
  constexpr double kLength = 1.257607e11, kEnergy = 0.1054811;
  ReferenceProfile ref;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (lineno == 1) continue;  // step number and time
    std::istringstream ss(line);
    double idx, r, rho, P, v;
    if (!(ss >> idx >> r >> rho >> P >> v)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      throw InputError("'" + path + "':" + std::to_string(lineno) + ": expected 'index r rho P v'");
    }
    ref.r.push_back(r / kLength);
    ref.density.push_back(rho);
    ref.pressure.push_back(P * 1e-16 / kEnergy);
    ref.velocity.push_back(v * 1e-8 / std::sqrt(kEnergy));
  }
  if (ref.r.size() < 2) throw InputError("'" + path + "': fewer than two rows");
  for (size_t k = 1; k < ref.r.size(); ++k)
    if (!(ref.r[k] > ref.r[k - 1])) throw InputError("'" + path + "': radii not increasing at row " + std::to_string(k + 1));
  return ref;
}

double mean_log_density_deviation(const Snapshot& s, const Vec3& centre, const ReferenceProfile& ref,
                                  double r_min, double r_max) {
  const ParticleStore& p = s.particles;
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < p.count(type_gas); ++i) {
    const double r = (p.pos[i] - centre).norm();
    if (r <= r_min || r >= r_max || !(p.density[i] > 0)) continue;
    sum += std::fabs(std::log10(p.density[i] / ref.density_at(r)));
    ++n;
  }
  if (n == 0) throw InputError("density deviation: no gas particles between the radii");
  return sum / double(n);
}

namespace {

SamplingStats stats_of(const std::vector<double>& v) {
  SamplingStats s;
  s.n = v.size();
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(ss / double(v.size() - 1)) : 0.0;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

}  // namespace

SamplingErrors sph_sampling_errors(const Snapshot& snap, const Vec3& centre, double r_max, double neighbours) {
  ParticleStore p = snap.particles;
  const size_t ng = p.count(type_gas);
  if (ng == 0) throw InputError("sampling errors: the snapshot has no gas particles");
  SphDensityParams prm;
  prm.neighbours = neighbours;
  prm.neighbour_tolerance = 1e-6;
  Octree tree;
  tree.build(p.pos, p.mass, std::vector<double>(p.size(), 0.0), 8);
  SphState now;
  now.resize(ng);
  for (size_t i = 0; i < ng; ++i) now.h[i] = p.smoothing_length[i];
  std::vector<uint32_t> gas(ng);
  std::iota(gas.begin(), gas.end(), 0u);
  sph_density(p, tree, gas, prm, Frame{}, now);
  const auto& order = tree.order();
  std::vector<double> unity, gradient;
  for (uint32_t i = 0; i < ng; ++i) {
    if ((p.pos[i] - centre).norm() >= r_max) continue;
    const double h = p.smoothing_length[i];
    const double c[3] = {p.pos[i][0], p.pos[i][1], p.pos[i][2]};
    double sum = 0;
    Vec3 grad = Vec3::Zero();
    tree.for_each_sph_in_ball(c, CubicSplineKernel::support * h, [&](uint32_t k, double r2, const double*) {
      const uint32_t j = order[k];
      const double r = std::sqrt(r2), vol = p.mass[j] / p.density[j];
      sum += vol * kernel_w<CubicSplineKernel>(r, h);
      if (r > 0) grad += vol * kernel_dw<CubicSplineKernel>(r, h) / r * (p.pos[i] - p.pos[j]);
    });
    unity.push_back(sum);
    gradient.push_back(h * grad.norm());
  }
  return {stats_of(unity), stats_of(gradient)};
}

CsvTable reference_table(const ReferenceProfile& ref, const std::string& path, double gamma) {
  CsvTable r;
  r.comments = {"1-D reference solution " + path + " in G = M = R = 1 units (docs/physics.md#evrard-reference)",
                "r: length, rho: mass/length^3, P: mass/(length time^2), u and v_r: velocity^2 and velocity"};
  r.columns = {"r", "rho", "P", "u", "v_r", "mach"};
  for (size_t k = 0; k < ref.r.size(); ++k) {
    const double rho = ref.density[k], P = ref.pressure[k], v = ref.velocity[k];
    r.rows.push_back({ref.r[k], rho, P, P / ((gamma - 1) * rho), v, std::fabs(v) / std::sqrt(gamma * P / rho)});
  }
  return r;
}

void profile_declare_params(Parameters& prm) {
  prm.declare({.section = "Profile", .key = "rmin", .type = ParamType::real, .default_value = "0.005",
               .unit = "internal length", .doc = "inner edge of the first shell", .min = 1e-300});
  prm.declare({.section = "Profile", .key = "rmax", .type = ParamType::real, .default_value = "2",
               .unit = "internal length", .doc = "outer edge of the last shell", .min = 1e-300});
  prm.declare({.section = "Profile", .key = "bins", .type = ParamType::integer, .default_value = "40",
               .doc = "number of logarithmic shells", .min = 1.0, .max = 100000.0});
  prm.declare({.section = "Profile", .key = "gamma", .type = ParamType::real, .default_value = "1.6666666666666667",
               .doc = "adiabatic index for P = (gamma - 1) rho u", .min = 1.0001});
  for (const char* k : {"centre_x", "centre_y", "centre_z"})
    prm.declare({.section = "Profile", .key = k, .type = ParamType::real, .default_value = "0",
                 .unit = "internal length", .doc = "profile centre"});
  prm.declare({.section = "Profile", .key = "reference", .type = ParamType::string, .default_value = "",
               .doc = "1-D reference profile in GADGET-4's ppm1oaf format: a file, or a name from data/evrard "
                      "(ppm1oaf_SM93_t0.8, Steinmetz & Mueller 1993 at t = 0.8); empty: none"});
  prm.declare({.section = "Profile", .key = "compare_rmin", .type = ParamType::real, .default_value = "0.05",
               .unit = "internal length", .doc = "inner radius of the density comparison"});
  prm.declare({.section = "Profile", .key = "compare_rmax", .type = ParamType::real, .default_value = "0.8",
               .unit = "internal length", .doc = "outer radius of the density comparison"});
}

void sampling_declare_params(Parameters& prm) {
  prm.declare({.section = "Sampling", .key = "rmax", .type = ParamType::real, .default_value = "0.7",
               .unit = "internal length", .doc = "use particles within this radius (the paper: 0.7, avoiding the edge)",
               .min = 1e-300});
  prm.declare({.section = "Sampling", .key = "neighbours", .type = ParamType::real, .default_value = "64",
               .doc = "N_ngb for the density solve", .min = 8.0, .max = 1000.0});
  for (const char* k : {"centre_x", "centre_y", "centre_z"})
    prm.declare({.section = "Sampling", .key = k, .type = ParamType::real, .default_value = "0",
                 .unit = "internal length", .doc = "centre"});
}

}  // namespace protogal
