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
  p.declare({.section = "Hydro", .key = "signal_velocity", .type = ParamType::string, .default_value = "pairs",
             .doc = "which pairs set particle i's v_sig for its Courant step: pairs (every pair it is in, also those "
                    "inside only the neighbour's kernel, as GADGET and SWIFT) or gather (only neighbours inside "
                    "its own kernel; the limiter still ties its step to theirs)",
             .choices = {"pairs", "gather"}});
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
  h.gather_signal_velocity = p.string("Hydro", "signal_velocity") == "gather";
  h.max_level_difference = static_cast<int>(p.integer("Hydro", "max_level_difference"));
  return h;
}

void SphState::resize(size_t n) {
  v.resize(n);
  for (auto* a : {&u, &rho, &h, &omega, &balsara, &pressure, &sound_speed, &hinv, &p_over_rho2}) a->resize(n);
}

void SphState::update_eos(const ParticleStore& p, const HydroParams& prm) {
  const size_t n = rho.size();
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) {
    const double uu = std::max(u[i], 0.0);
    pressure[i] = (prm.gamma - 1) * rho[i] * uu;
    sound_speed[i] = std::sqrt(prm.gamma * (prm.gamma - 1) * uu);
    hinv[i] = 1.0 / h[i];
    p_over_rho2[i] = pressure[i] / (omega[i] * rho[i] * rho[i]);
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
  double dx, dy, dz, r2, r, m;
  uint32_t j;  // store index
};

/// rho(h), d rho/dh and N_eff(h) from cached neighbours (self included at r = 0).
struct DensitySum {
  double rho = 0, drho_dh = 0;
};

DensitySum density_sum(const std::vector<Neighbour>& nb, double h) {
  // The kernels vanish beyond the support, so every cached neighbour can enter the sum.
  double rho = 0, drho_dh = 0;
  const size_t n = nb.size();
#pragma omp simd reduction(+ : rho, drho_dh)
  for (size_t k = 0; k < n; ++k) {
    rho += nb[k].m * kernel_w<Kernel>(nb[k].r, h);
    drho_dh += nb[k].m * kernel_dwdh<Kernel>(nb[k].r, h);
  }
  return {rho, drho_dh};
}

double neighbour_number(double rho, double h, double m) {
  const double H = Kernel::support * h;
  return 4.0 * M_PI / 3.0 * H * H * H * rho / m;
}

}  // namespace

namespace {

constexpr int kSphGroup = 32;  // targets sharing one tree walk

/// The active gas particles (store indices), grouped by small tree nodes in tree order.
std::vector<std::vector<uint32_t>> group_targets(const Octree& tree, const std::vector<uint32_t>& active_gas) {
  std::vector<uint8_t> flag(tree.size(), 0);
  std::vector<uint32_t> pos_of(tree.size());
  const auto& order = tree.order();
  for (size_t k = 0; k < order.size(); ++k) pos_of[order[k]] = static_cast<uint32_t>(k);
  for (uint32_t i : active_gas) flag[pos_of[i]] = 1;
  std::vector<std::vector<uint32_t>> groups;
  for (uint32_t g : tree.groups(kSphGroup)) {
    const OctreeNode& nd = tree.nodes()[g];
    std::vector<uint32_t> members;
    for (uint32_t k = nd.begin; k < nd.end; ++k)
      if (flag[k]) members.push_back(order[k]);
    if (!members.empty()) groups.push_back(std::move(members));
  }
  return groups;
}

void bounding_box(const ParticleStore& p, const std::vector<uint32_t>& members, double lo[3], double hi[3]) {
  for (int d = 0; d < 3; ++d) { lo[d] = HUGE_VAL; hi[d] = -HUGE_VAL; }
  for (uint32_t i : members)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], p.pos[i][d]);
      hi[d] = std::max(hi[d], p.pos[i][d]);
    }
}

}  // namespace

HydroStats sph_density(ParticleStore& p, Octree& tree, const std::vector<uint32_t>& active_gas,
                       const HydroParams& prm, SphState& now) {
  const size_t n_gas = p.count(type_gas);
  const auto& order = tree.order();
  const double h_min = prm.min_h_over_softening * prm.gas_softening;
  const double vfac = 1 / prm.scale_factor, hubble_flow = prm.scale_factor * prm.hubble;  // comoving frame
  uint64_t iterations = 0, failures = 0;
  // Supports used by the walk: other particles' predicted h (only the targets' change here).
  std::vector<double> support(n_gas);
  for (size_t i = 0; i < n_gas; ++i) support[i] = Kernel::support * now.h[i];
  tree.set_sph_support(support, n_gas);

  // A starting h for particles that have none: from the mean density of the gas' bounding box.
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
    h_start = std::cbrt(3.0 * prm.neighbours * (m / double(std::max<size_t>(n_gas, 1))) / (4 * M_PI * m / vol)) /
              Kernel::support;
  }
  const auto groups = group_targets(tree, active_gas);
  constexpr double kReach = 1.1;  // candidates gathered to 1.1 x the support, so h may grow 10% without a new walk

#pragma omp parallel reduction(+ : iterations, failures)
  {
    std::vector<Neighbour> candidates, nb;
#pragma omp for schedule(dynamic, 2)
    for (size_t gi = 0; gi < groups.size(); ++gi) {
      const auto& members = groups[gi];
      double lo[3], hi[3], hmax = 0;
      bounding_box(p, members, lo, hi);
      for (uint32_t i : members) hmax = std::max(hmax, now.h[i] > 0 ? now.h[i] : h_start);
      const double group_radius = kReach * Kernel::support * hmax;
      candidates.clear();
      tree.for_each_sph_near_box(lo, hi, group_radius, false, [&](uint32_t k) {
        candidates.push_back({tree.x()[k], tree.y()[k], tree.z()[k], 0, 0, p.mass[order[k]], order[k]});
      });
      for (uint32_t i : members) {
        const double c[3] = {p.pos[i][0], p.pos[i][1], p.pos[i][2]};
        const double mi = p.mass[i];
        double h = now.h[i] > 0 ? now.h[i] : h_start;
        double cached_radius = 0;
        // Neighbours within `radius`, from the group's candidates while they reach that far.
        auto gather = [&](double radius) {
          nb.clear();
          if (radius <= group_radius) {
            const double r2max = radius * radius;
            for (const auto& q : candidates) {
              const double dx = q.dx - c[0], dy = q.dy - c[1], dz = q.dz - c[2];
              const double r2 = dx * dx + dy * dy + dz * dz;
              if (r2 < r2max) nb.push_back({dx, dy, dz, r2, std::sqrt(r2), q.m, q.j});
            }
          } else {
            tree.for_each_sph_in_ball(c, radius, [&](uint32_t k, double r2) {
              const uint32_t j = order[k];
              nb.push_back({tree.x()[k] - c[0], tree.y()[k] - c[1], tree.z()[k] - c[2], r2, std::sqrt(r2), p.mass[j], j});
            });
          }
          cached_radius = radius;
        };
        gather(std::min(group_radius, kReach * Kernel::support * h));
        // Newton iteration on f(h) = N_eff(h) - N_ngb, safeguarded by bisection once bracketed.
        double lo_h = 0, hi_h = HUGE_VAL;
        DensitySum s;
        bool converged = false;
        int it = 0;
        for (; it < 100; ++it) {
          if (Kernel::support * h > cached_radius) gather(kReach * Kernel::support * h);
          s = density_sum(nb, h);
          const double f = neighbour_number(s.rho, h, mi) - prm.neighbours;
          if (std::fabs(f) <= prm.neighbour_tolerance * prm.neighbours) {
            converged = true;
            break;
          }
          if (h <= h_min && f > 0) {  // the floor holds more than N_ngb neighbours: keep it
            converged = true;
            break;
          }
          if (f < 0) lo_h = std::max(lo_h, h);
          else hi_h = std::min(hi_h, h);
          // dN/dh = 4 pi (2h)^2 2 rho / m + (4 pi/3)(2h)^3 drho/dh / m
          const double H = Kernel::support * h;
          const double dfdh = (4 * M_PI * H * H * Kernel::support * s.rho + 4.0 * M_PI / 3.0 * H * H * H * s.drho_dh) / mi;
          double hn = dfdh > 0 ? h - f / dfdh : (f < 0 ? 2 * h : 0.5 * h);
          hn = std::clamp(hn, 0.7 * h, 1.4 * h);
          if (hi_h < HUGE_VAL && (hn <= lo_h || hn >= hi_h)) hn = lo_h > 0 ? 0.5 * (lo_h + hi_h) : 0.5 * hi_h;
          if (hi_h < HUGE_VAL && hi_h - lo_h < 1e-12 * hi_h) {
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
          const double r = n.r;
          const double dw = kernel_dw<Kernel>(r, h) / r;  // grad_i W = dw * (x_i - x_j)
          const Vec3 rij(-n.dx, -n.dy, -n.dz);
          const Vec3 vji = vfac * (now.v[n.j] - now.v[i]) - hubble_flow * rij;
          div += n.m * dw * vji.dot(rij);
          curl += n.m * dw * rij.cross(vji);
        }
        const double norm = vfac / (omega * s.rho);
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
  }
  for (uint32_t i : active_gas) support[i] = Kernel::support * now.h[i];
  tree.set_sph_support(support, n_gas);
  HydroStats st;
  st.density_iterations = iterations;
  st.not_converged = failures;
  return st;
}

HydroStats sph_forces(ParticleStore& p, const Octree& tree, const std::vector<uint32_t>& active_gas,
                      const HydroParams& prm, const SphState& now, std::vector<std::vector<uint32_t>>* neighbours,
                      std::vector<Vec3>* hydro_acc) {
  const auto& order = tree.order();
  const double vfac = 1 / prm.scale_factor, hubble_flow = prm.scale_factor * prm.hubble;  // comoving frame
  if (neighbours && neighbours->size() < active_gas.size()) neighbours->resize(active_gas.size());
  std::vector<int32_t> slot;  // position of each target in active_gas, for `neighbours`
  if (neighbours) {
    slot.assign(p.count(type_gas), -1);
    for (size_t a = 0; a < active_gas.size(); ++a) slot[active_gas[a]] = static_cast<int32_t>(a);
  }
  const auto groups = group_targets(tree, active_gas);
  const auto& X = tree.x();
  const auto& Y = tree.y();
  const auto& Z = tree.z();
  const auto& HS = tree.sph_support();
  uint64_t pairs = 0;
#pragma omp parallel reduction(+ : pairs)
  {
    std::vector<uint32_t> candidates;
#pragma omp for schedule(dynamic, 2)
    for (size_t gi = 0; gi < groups.size(); ++gi) {
      const auto& members = groups[gi];
      double lo[3], hi[3], hmax = 0;
      bounding_box(p, members, lo, hi);
      for (uint32_t i : members) hmax = std::max(hmax, now.h[i]);
      candidates.clear();
      tree.for_each_sph_near_box(lo, hi, Kernel::support * hmax, true, [&](uint32_t k) { candidates.push_back(k); });
      for (uint32_t i : members) {
        const double c[3] = {p.pos[i][0], p.pos[i][1], p.pos[i][2]};
        const double hi_ = now.h[i], hinv_i = now.hinv[i], rhoi = now.rho[i];
        const double Hi2 = (Kernel::support * hi_) * (Kernel::support * hi_);
        const double Pi_rho2 = now.p_over_rho2[i];
        const double ci = now.sound_speed[i], bi = now.balsara[i];
        const double vix = now.v[i][0], viy = now.v[i][1], viz = now.v[i][2];
        double ax = 0, ay = 0, az = 0, dudt = 0, vsig_max = 2 * ci;
        std::vector<uint32_t>* list = neighbours ? &(*neighbours)[slot[i]] : nullptr;
        if (list) list->clear();
        for (uint32_t k : candidates) {
          const double dx = c[0] - X[k], dy = c[1] - Y[k], dz = c[2] - Z[k];
          const double r2 = dx * dx + dy * dy + dz * dz;
          if (r2 >= Hi2 && r2 >= HS[k] * HS[k]) continue;
          const uint32_t j = order[k];
          if (j == i) continue;
          if (list) list->push_back(j);
          const double r = std::sqrt(r2), rinv = 1.0 / r;
          const double dwi = kernel_dw_hinv<Kernel>(r, hinv_i), dwj = kernel_dw_hinv<Kernel>(r, now.hinv[j]);
          const double vx = vfac * (vix - now.v[j][0]) + hubble_flow * dx;
          const double vy = vfac * (viy - now.v[j][1]) + hubble_flow * dy;
          const double vz = vfac * (viz - now.v[j][2]) + hubble_flow * dz;
          const double vdotr = vx * dx + vy * dy + vz * dz;
          const double cj = now.sound_speed[j];
          double visc = 0;
          if (vdotr < 0) {
            const double hbar = 0.5 * (hi_ + now.h[j]);
            const double mu = hbar * vdotr / (r2 + prm.eta2 * hbar * hbar);
            visc = (-prm.alpha * 0.5 * (ci + cj) * mu + prm.beta * mu * mu) / (0.5 * (rhoi + now.rho[j])) * 0.5 *
                   (bi + now.balsara[j]);
            if (!prm.gather_signal_velocity || r2 < Hi2) vsig_max = std::max(vsig_max, ci + cj - 3 * vdotr * rinv);
          } else {
            vsig_max = std::max(vsig_max, ci + cj);
          }
          const double mj = p.mass[j];
          const double dwbar = 0.5 * (dwi + dwj);
          // grad_i W = dW/dr (x_i - x_j) / r
          const double f = mj * (Pi_rho2 * dwi + now.p_over_rho2[j] * dwj + visc * dwbar) * rinv;
          ax -= f * dx;
          ay -= f * dy;
          az -= f * dz;
          dudt += mj * (Pi_rho2 * dwi + 0.5 * visc * dwbar) * vdotr * rinv;
          ++pairs;
        }
        p.acc[i] += Vec3(ax, ay, az);
        if (hydro_acc) (*hydro_acc)[i] = Vec3(ax, ay, az);
        p.internal_energy_rate[i] = dudt * vfac;
        p.signal_velocity[i] = vsig_max;
      }
    }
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
