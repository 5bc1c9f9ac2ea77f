#include "sph.hpp"

#include <algorithm>
#include <cmath>

#include "error.hpp"
#include "kernel.hpp"

namespace protogal {

using Kernel = CubicSplineKernel;

void HydroParams::declare(Parameters& p) {
  p.declare({.section = "Hydro", .key = "gamma", .type = ParamType::real, .default_value = "1.6666666666666667",
             .doc = "adiabatic index of the ideal gas", .min = 1.0001, .max = 10.0});
  p.declare({.section = "Hydro", .key = "neighbours", .type = ParamType::real, .default_value = "64",
             .doc = "N_ngb: (4 pi/3) (2h)^3 rho = N_ngb m (the paper: 64; Hernquist & Katz: 32)", .min = 8.0, .max = 1000.0});
  p.declare({.section = "Hydro", .key = "neighbour_tolerance", .type = ParamType::real, .default_value = "1e-3",
             .doc = "relative tolerance of the smoothing-length iteration on N_ngb", .min = 1e-10, .max = 0.5});
  p.declare({.section = "Hydro", .key = "min_h_over_softening", .type = ParamType::real, .default_value = "0",
             .doc = "smallest smoothing length h in units of the gas softening (0: no limit)", .min = 0.0});
  p.declare({.section = "Hydro", .key = "alpha", .type = ParamType::real, .default_value = "1",
             .doc = "artificial viscosity alpha (Monaghan & Gingold)", .min = 0.0, .max = 10.0});
  p.declare({.section = "Hydro", .key = "beta", .type = ParamType::real, .default_value = "2",
             .doc = "artificial viscosity beta", .min = 0.0, .max = 20.0});
  p.declare({.section = "Hydro", .key = "eta2", .type = ParamType::real, .default_value = "0.01",
             .doc = "eta^2 in mu_ij = hbar v.r / (r^2 + eta^2 hbar^2)", .min = 1e-8, .max = 1.0});
  p.declare({.section = "Hydro", .key = "balsara", .type = ParamType::boolean, .default_value = "false",
             .doc = "Balsara (1995) switch on the viscosity (off in the paper-era runs)"});
  p.declare({.section = "Hydro", .key = "courant", .type = ParamType::real, .default_value = "0.3",
             .doc = "Courant factor: dt_i = courant * 2 h_i / v_sig,i (GADGET's CourantFac 0.15 is 0.3 here: "
                    "its step is 2 CourantFac h_GADGET / v_sig with h_GADGET = 2h)",
             .min = 1e-4, .max = 1.0});
  p.declare({.section = "Hydro", .key = "max_level_difference", .type = ParamType::integer, .default_value = "2",
             .doc = "time-step limiter (Saitoh & Makino 2009): a gas neighbour's step is at most 2^this "
                    "times longer; longer ones are woken up",
             .min = 1.0, .max = 10.0});
}

HydroParams HydroParams::from(const Parameters& p, double gas_softening) {
  HydroParams h;
  h.gamma = p.real("Hydro", "gamma");
  h.neighbours = p.real("Hydro", "neighbours");
  h.neighbour_tolerance = p.real("Hydro", "neighbour_tolerance");
  h.min_h_over_softening = p.real("Hydro", "min_h_over_softening");
  h.gas_softening = gas_softening;
  h.alpha = p.real("Hydro", "alpha");
  h.beta = p.real("Hydro", "beta");
  h.eta2 = p.real("Hydro", "eta2");
  h.balsara = p.boolean("Hydro", "balsara");
  h.courant = p.real("Hydro", "courant");
  h.max_level_difference = static_cast<int>(p.integer("Hydro", "max_level_difference"));
  return h;
}

void SphState::resize(size_t n) {
  v.resize(n);
  for (auto* a : {&u, &rho, &h, &omega, &balsara, &pressure, &sound_speed}) a->resize(n);
}

void SphState::update_eos(const ParticleStore& p, const HydroParams& prm) {
  const size_t n = rho.size();
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) {
    const double uu = std::max(u[i], 0.0);
    pressure[i] = (prm.gamma - 1) * rho[i] * uu;
    sound_speed[i] = std::sqrt(prm.gamma * (prm.gamma - 1) * uu);
    if (prm.balsara) {
      const double div = std::fabs(p.velocity_divergence[i]), curl = p.velocity_curl[i];
      const double denom = div + curl + 1e-4 * sound_speed[i] / std::max(h[i], 1e-300);
      balsara[i] = denom > 0 ? div / denom : 1.0;
    } else {
      balsara[i] = 1.0;
    }
  }
}

namespace {

struct Neighbour {
  double dx, dy, dz, r2, m;
  uint32_t j;  // store index
};

/// rho(h), d rho/dh and N_eff(h) from cached neighbours (self included at r = 0).
struct DensitySum {
  double rho = 0, drho_dh = 0;
};

DensitySum density_sum(const std::vector<Neighbour>& nb, double h) {
  DensitySum s;
  const double support2 = (Kernel::support * h) * (Kernel::support * h);
  for (const auto& n : nb) {
    if (n.r2 >= support2) continue;
    const double r = std::sqrt(n.r2);
    s.rho += n.m * kernel_w<Kernel>(r, h);
    s.drho_dh += n.m * kernel_dwdh<Kernel>(r, h);
  }
  return s;
}

double neighbour_number(double rho, double h, double m) {
  const double H = Kernel::support * h;
  return 4.0 * M_PI / 3.0 * H * H * H * rho / m;
}

}  // namespace

HydroStats sph_density(ParticleStore& p, Octree& tree, const std::vector<uint32_t>& active_gas,
                       const HydroParams& prm, SphState& now) {
  const size_t n_gas = p.count(type_gas);
  const auto& order = tree.order();
  const double h_min = prm.min_h_over_softening * prm.gas_softening;
  uint64_t iterations = 0, failures = 0;
  // Supports used by the walk: other particles' predicted h (only the targets' change here).
  std::vector<double> support(n_gas);
  for (size_t i = 0; i < n_gas; ++i) support[i] = Kernel::support * now.h[i];
  tree.set_sph_support(support, n_gas);

  // A starting h for particles that have none: from the mean density of the gas' bounding sphere.
  double h_start = 0;
  {
    Vec3 lo = p.pos[0], hi = p.pos[0];
    double m = 0;
    for (size_t i = 0; i < n_gas; ++i) {
      lo = lo.cwiseMin(p.pos[i]);
      hi = hi.cwiseMax(p.pos[i]);
      m += p.mass[i];
    }
    const double vol = std::max((hi - lo).prod(), 1e-300);
    const double rho_mean = m / vol;
    h_start = std::cbrt(3.0 * prm.neighbours * (m / double(std::max<size_t>(n_gas, 1))) / (4 * M_PI * rho_mean)) /
              Kernel::support;
  }

#pragma omp parallel reduction(+ : iterations, failures)
  {
    std::vector<Neighbour> nb;
#pragma omp for schedule(dynamic, 16)
    for (size_t a = 0; a < active_gas.size(); ++a) {
      const uint32_t i = active_gas[a];
      const double c[3] = {p.pos[i][0], p.pos[i][1], p.pos[i][2]};
      const double mi = p.mass[i];
      double h = now.h[i] > 0 ? now.h[i] : h_start;
      double cached_radius = 0;
      auto gather = [&](double radius) {
        nb.clear();
        tree.for_each_sph_in_ball(c, radius, [&](uint32_t k, double r2) {
          const uint32_t j = order[k];
          nb.push_back({tree.x()[k] - c[0], tree.y()[k] - c[1], tree.z()[k] - c[2], r2, p.mass[j], j});
        });
        cached_radius = radius;
      };
      gather(1.25 * Kernel::support * h);
      // Newton iteration on f(h) = N_eff(h) - N_ngb, safeguarded by bisection once bracketed.
      double lo = 0, hi = HUGE_VAL;
      DensitySum s;
      bool converged = false;
      int it = 0;
      for (; it < 100; ++it) {
        if (Kernel::support * h > cached_radius) gather(1.25 * Kernel::support * h);
        s = density_sum(nb, h);
        const double neff = neighbour_number(s.rho, h, mi);
        const double f = neff - prm.neighbours;
        if (std::fabs(f) <= prm.neighbour_tolerance * prm.neighbours) {
          converged = true;
          break;
        }
        if (h <= h_min && f > 0) {  // the floor holds more than N_ngb neighbours: keep it
          converged = true;
          break;
        }
        if (f < 0) lo = std::max(lo, h);
        else hi = std::min(hi, h);
        // dN/dh = 4 pi (2h)^2 2 rho / m + (4 pi/3)(2h)^3 drho/dh / m
        const double H = Kernel::support * h;
        const double dfdh = (4 * M_PI * H * H * Kernel::support * s.rho + 4.0 * M_PI / 3.0 * H * H * H * s.drho_dh) / mi;
        double hn = dfdh > 0 ? h - f / dfdh : (f < 0 ? 2 * h : 0.5 * h);
        hn = std::clamp(hn, 0.7 * h, 1.4 * h);
        if (hi < HUGE_VAL && (hn <= lo || hn >= hi)) hn = lo > 0 ? 0.5 * (lo + hi) : 0.5 * hi;
        if (hi < HUGE_VAL && hi - lo < 1e-12 * hi) {
          converged = true;
          break;
        }
        h = std::max(hn, h_min);
      }
      iterations += it + 1;
      if (!converged) ++failures;
      s = density_sum(nb, h);
      // Velocity divergence and curl with the predicted velocities (grad-h corrected).
      const double omega = 1.0 + h / (3.0 * s.rho) * s.drho_dh;
      double div = 0;
      Vec3 curl = Vec3::Zero();
      const double support2 = (Kernel::support * h) * (Kernel::support * h);
      for (const auto& n : nb) {
        if (n.r2 >= support2 || n.r2 == 0) continue;
        const double r = std::sqrt(n.r2);
        const double dw = kernel_dw<Kernel>(r, h) / r;  // grad_i W = dw * (x_i - x_j)
        const Vec3 rij(-n.dx, -n.dy, -n.dz);
        const Vec3 vji = now.v[n.j] - now.v[i];
        div += n.m * dw * vji.dot(rij);
        curl += n.m * dw * rij.cross(vji);
      }
      const double norm = 1.0 / (omega * s.rho);
      p.density[i] = s.rho;
      p.smoothing_length[i] = h;
      p.grad_h_omega[i] = omega;
      p.velocity_divergence[i] = div * norm;
      p.velocity_curl[i] = curl.norm() * norm;
      now.rho[i] = s.rho;
      now.h[i] = h;
      now.omega[i] = omega;
    }
  }
  for (uint32_t i : active_gas) support[i] = Kernel::support * now.h[i];
  tree.set_sph_support(support, n_gas);
  HydroStats st;
  st.density_iterations = iterations;
  st.not_converged = failures;
  return st;
}

HydroStats sph_forces(ParticleStore& p, const Octree& tree, const std::vector<uint32_t>& active_gas,
                      const HydroParams& prm, const SphState& now, std::vector<std::vector<uint32_t>>* neighbours) {
  const auto& order = tree.order();
  if (neighbours && neighbours->size() < active_gas.size()) neighbours->resize(active_gas.size());
  uint64_t pairs = 0;
#pragma omp parallel for schedule(dynamic, 16) reduction(+ : pairs)
  for (size_t a = 0; a < active_gas.size(); ++a) {
    const uint32_t i = active_gas[a];
    const double c[3] = {p.pos[i][0], p.pos[i][1], p.pos[i][2]};
    const double hi = now.h[i], rhoi = now.rho[i];
    const double Pi_rho2 = now.pressure[i] / (now.omega[i] * rhoi * rhoi);
    const double ci = now.sound_speed[i];
    const Vec3 vi = now.v[i];
    Vec3 acc = Vec3::Zero();
    double dudt = 0, vsig_max = 2 * ci;
    std::vector<uint32_t>* list = neighbours ? &(*neighbours)[a] : nullptr;
    if (list) list->clear();
    tree.for_each_sph_pair(c, Kernel::support * hi, [&](uint32_t k, double r2) {
      const uint32_t j = order[k];
      if (j == i) return;
      if (list) list->push_back(j);
      const double r = std::sqrt(r2);
      const Vec3 rij(c[0] - tree.x()[k], c[1] - tree.y()[k], c[2] - tree.z()[k]);
      const Vec3 rhat = rij / r;
      const double hj = now.h[j], rhoj = now.rho[j];
      const double dwi = kernel_dw<Kernel>(r, hi), dwj = kernel_dw<Kernel>(r, hj);
      const double dwbar = 0.5 * (dwi + dwj);
      const Vec3 vij = vi - now.v[j];
      const double vdotr = vij.dot(rij);
      const double cj = now.sound_speed[j];
      double visc = 0;
      if (vdotr < 0) {
        const double hbar = 0.5 * (hi + hj);
        const double mu = hbar * vdotr / (r2 + prm.eta2 * hbar * hbar);
        visc = (-prm.alpha * 0.5 * (ci + cj) * mu + prm.beta * mu * mu) / (0.5 * (rhoi + rhoj)) * 0.5 *
               (now.balsara[i] + now.balsara[j]);
        vsig_max = std::max(vsig_max, ci + cj - 3 * vdotr / r);
      } else {
        vsig_max = std::max(vsig_max, ci + cj);
      }
      const double Pj_rho2 = now.pressure[j] / (now.omega[j] * rhoj * rhoj);
      const double mj = p.mass[j];
      acc -= mj * (Pi_rho2 * dwi + Pj_rho2 * dwj + visc * dwbar) * rhat;
      dudt += mj * (Pi_rho2 * dwi + 0.5 * visc * dwbar) * vij.dot(rhat);
      ++pairs;
    });
    p.acc[i] += acc;
    p.internal_energy_rate[i] = dudt;
    p.signal_velocity[i] = vsig_max;
  }
  HydroStats st;
  st.neighbour_pairs = pairs;
  return st;
}

double sph_courant_timestep(const ParticleStore& p, size_t i, const HydroParams& prm) {
  const double v = p.signal_velocity[i];
  if (!(v > 0)) return HUGE_VAL;
  return prm.courant * Kernel::support * p.smoothing_length[i] / v;
}

}  // namespace protogal
