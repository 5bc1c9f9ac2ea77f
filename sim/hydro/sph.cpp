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

/// Neighbours of one target as columns (so the sums over them vectorise): offsets
/// x_j - x_i, distance, mass and store index; the first `n` entries are in use.
struct NeighbourColumns {
  std::vector<double> dx, dy, dz, r, m;
  std::vector<uint32_t> j;
  size_t n = 0;
  void reserve(size_t cap) {
    if (j.size() >= cap) return;
    for (auto* c : {&dx, &dy, &dz, &r, &m}) c->resize(cap);
    j.resize(cap);
  }
  void push(double x, double y, double z, double mass, uint32_t index) {
    reserve(std::max<size_t>(16, 2 * (n + 1)));
    dx[n] = x;
    dy[n] = y;
    dz[n] = z;
    m[n] = mass;
    j[n] = index;
    ++n;
  }
  /// Distances of all entries (after the offsets are filled).
  void set_distances() {
    const double *X = dx.data(), *Y = dy.data(), *Z = dz.data();
    double* R = r.data();
#pragma omp simd
    for (size_t k = 0; k < n; ++k) R[k] = std::sqrt(X[k] * X[k] + Y[k] * Y[k] + Z[k] * Z[k]);
  }
};

/// rho(h), d rho/dh and N_eff(h) from cached neighbours (self included at r = 0).
struct DensitySum {
  double rho = 0, drho_dh = 0;
};

DensitySum density_sum(const NeighbourColumns& nb, double h) {
  // The kernels vanish beyond the support, so every cached neighbour can enter the sum.
  double rho = 0, drho_dh = 0;
  const double *R = nb.r.data(), *M = nb.m.data();
  const size_t n = nb.n;
#pragma omp simd reduction(+ : rho, drho_dh)
  for (size_t k = 0; k < n; ++k) {
    rho += M[k] * kernel_w<Kernel>(R[k], h);
    drho_dh += M[k] * kernel_dwdh<Kernel>(R[k], h);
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

  const double* vel = packed_doubles(now.v);

#pragma omp parallel reduction(+ : iterations, failures)
  {
    NeighbourColumns candidates, nb;  // candidates hold absolute positions
#pragma omp for schedule(dynamic, 2)
    for (size_t gi = 0; gi < groups.size(); ++gi) {
      const auto& members = groups[gi];
      double lo[3], hi[3], hmax = 0;
      bounding_box(p, members, lo, hi);
      for (uint32_t i : members) hmax = std::max(hmax, now.h[i] > 0 ? now.h[i] : h_start);
      const double group_radius = kReach * Kernel::support * hmax;
      candidates.n = 0;
      tree.for_each_sph_near_box(lo, hi, group_radius, false, [&](uint32_t k) {
        candidates.push(tree.x()[k], tree.y()[k], tree.z()[k], p.mass[order[k]], order[k]);
      });
      nb.reserve(candidates.n);
      for (uint32_t i : members) {
        const double c[3] = {p.pos[i][0], p.pos[i][1], p.pos[i][2]};
        const double mi = p.mass[i];
        double h = now.h[i] > 0 ? now.h[i] : h_start;
        double cached_radius = 0;
        // Neighbours within `radius`, from the group's candidates while they reach that far
        // (kept without a branch: whether a candidate is inside is unpredictable).
        auto gather = [&](double radius) {
          nb.n = 0;
          if (radius <= group_radius) {
            const double r2max = radius * radius;
            const double *CX = candidates.dx.data(), *CY = candidates.dy.data(), *CZ = candidates.dz.data(),
                         *CM = candidates.m.data();
            const uint32_t* CJ = candidates.j.data();
            double *NX = nb.dx.data(), *NY = nb.dy.data(), *NZ = nb.dz.data(), *NM = nb.m.data();
            uint32_t* NJ = nb.j.data();
            size_t n = 0;
            for (size_t q = 0; q < candidates.n; ++q) {
              const double dx = CX[q] - c[0], dy = CY[q] - c[1], dz = CZ[q] - c[2];
              NX[n] = dx;
              NY[n] = dy;
              NZ[n] = dz;
              NM[n] = CM[q];
              NJ[n] = CJ[q];
              n += dx * dx + dy * dy + dz * dz < r2max;
            }
            nb.n = n;
          } else {
            tree.for_each_sph_in_ball(c, radius, [&](uint32_t k, double) {
              nb.push(tree.x()[k] - c[0], tree.y()[k] - c[1], tree.z()[k] - c[2], p.mass[order[k]], order[k]);
            });
          }
          nb.set_distances();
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
        // Velocity divergence and curl with the predicted velocities (grad-h corrected);
        // grad_i W = dW/dr (x_i - x_j) / r, zero beyond the support and for i itself.
        const double omega = 1.0 + h / (3.0 * s.rho) * s.drho_dh;
        const double vix = vel[3 * i], viy = vel[3 * i + 1], viz = vel[3 * i + 2];
        double div = 0, curl_x = 0, curl_y = 0, curl_z = 0;
        const double *DX = nb.dx.data(), *DY = nb.dy.data(), *DZ = nb.dz.data(), *R = nb.r.data(), *M = nb.m.data();
        const uint32_t* J = nb.j.data();
#pragma omp simd reduction(+ : div, curl_x, curl_y, curl_z)
        for (size_t q = 0; q < nb.n; ++q) {
          const uint32_t j = J[q];
          const double r = R[q] > 0 ? R[q] : 1.0;
          const double mdw = R[q] > 0 ? M[q] * kernel_dw<Kernel>(r, h) / r : 0.0;
          const double rx = -DX[q], ry = -DY[q], rz = -DZ[q];  // x_i - x_j
          const double vx = vfac * (vel[3 * j] - vix) - hubble_flow * rx;  // v_j - v_i
          const double vy = vfac * (vel[3 * j + 1] - viy) - hubble_flow * ry;
          const double vz = vfac * (vel[3 * j + 2] - viz) - hubble_flow * rz;
          div += mdw * (vx * rx + vy * ry + vz * rz);
          curl_x += mdw * (ry * vz - rz * vy);
          curl_y += mdw * (rz * vx - rx * vz);
          curl_z += mdw * (rx * vy - ry * vx);
        }
        const double norm = vfac / (omega * s.rho);
        p.density[i] = s.rho;
        p.smoothing_length[i] = h;
        p.grad_h_omega[i] = omega;
        p.velocity_divergence[i] = div * norm;
        p.velocity_curl[i] = std::sqrt(curl_x * curl_x + curl_y * curl_y + curl_z * curl_z) * norm;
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
  // Raw columns: the compiler cannot tell that the pair list does not alias them, and the
  // pair loop vectorises over them.
  const double *X = tree.x().data(), *Y = tree.y().data(), *Z = tree.z().data(), *HS = tree.sph_support().data();
  const uint32_t* order_of = order.data();
  const double *pos = packed_doubles(p.pos), *vel = packed_doubles(now.v);
  const double *hinv = now.hinv.data(), *hsm = now.h.data(), *rho = now.rho.data(), *sound = now.sound_speed.data(),
               *balsara = now.balsara.data(), *p_over_rho2 = now.p_over_rho2.data(), *mass = p.mass.data();
  uint64_t pairs = 0;
#pragma omp parallel reduction(+ : pairs)
  {
    std::vector<uint32_t> candidates, partners;
#pragma omp for schedule(dynamic, 2)
    for (size_t gi = 0; gi < groups.size(); ++gi) {
      const auto& members = groups[gi];
      double lo[3], hi[3], hmax = 0;
      bounding_box(p, members, lo, hi);
      for (uint32_t i : members) hmax = std::max(hmax, now.h[i]);
      candidates.clear();
      tree.for_each_sph_near_box(lo, hi, Kernel::support * hmax, true, [&](uint32_t k) { candidates.push_back(k); });
      partners.resize(candidates.size());
      for (uint32_t i : members) {
        const double c[3] = {p.pos[i][0], p.pos[i][1], p.pos[i][2]};
        const double hi_ = now.h[i], hinv_i = now.hinv[i], rhoi = now.rho[i];
        const double Hi2 = (Kernel::support * hi_) * (Kernel::support * hi_);
        // The pairs first, without branches (whether a candidate is inside either kernel
        // is unpredictable), then the pair terms on that compact list.
        size_t n_pairs = 0;
        uint32_t* out = partners.data();
        for (const uint32_t k : candidates) {
          const double dx = c[0] - X[k], dy = c[1] - Y[k], dz = c[2] - Z[k];
          const double r2 = dx * dx + dy * dy + dz * dz;
          const uint32_t j = order_of[k];
          out[n_pairs] = j;
          n_pairs += (r2 < std::max(Hi2, HS[k] * HS[k])) & (j != i);
        }
        const double Pi_rho2 = now.p_over_rho2[i];
        const double ci = now.sound_speed[i], bi = now.balsara[i];
        const double vix = now.v[i][0], viy = now.v[i][1], viz = now.v[i][2];
        const bool gather_vsig = prm.gather_signal_velocity;
        const double alpha = prm.alpha, beta = prm.beta, eta2 = prm.eta2;
        double ax = 0, ay = 0, az = 0, dudt = 0, vsig_max = 2 * ci;
        const uint32_t* J = partners.data();
        // Offsets are recomputed here: cheaper than storing them for every candidate above.
#pragma omp simd reduction(+ : ax, ay, az, dudt) reduction(max : vsig_max)
        for (size_t q = 0; q < n_pairs; ++q) {
          const uint32_t j = J[q];
          const double dx = c[0] - pos[3 * j], dy = c[1] - pos[3 * j + 1], dz = c[2] - pos[3 * j + 2];
          const double r2 = dx * dx + dy * dy + dz * dz;
          const double r = std::sqrt(r2), rinv = 1.0 / r;
          const double dwi = kernel_dw_hinv<Kernel>(r, hinv_i), dwj = kernel_dw_hinv<Kernel>(r, hinv[j]);
          const double vx = vfac * (vix - vel[3 * j]) + hubble_flow * dx;
          const double vy = vfac * (viy - vel[3 * j + 1]) + hubble_flow * dy;
          const double vz = vfac * (viz - vel[3 * j + 2]) + hubble_flow * dz;
          const double vdotr = vx * dx + vy * dy + vz * dz;
          const double cj = sound[j];
          // Viscosity only between approaching particles (mu = 0 otherwise).
          const double hbar = 0.5 * (hi_ + hsm[j]);
          const double mu = hbar * std::min(vdotr, 0.0) / (r2 + eta2 * hbar * hbar);
          const double visc = (-alpha * 0.5 * (ci + cj) * mu + beta * mu * mu) / (0.5 * (rhoi + rho[j])) * 0.5 *
                              (bi + balsara[j]);
          // Approaching pairs give v_sig = c_i + c_j - 3 v.r/r; with gather, only inside i's own kernel.
          const bool counts = !(vdotr < 0 && gather_vsig && r2 >= Hi2);
          vsig_max = std::max(vsig_max, counts ? ci + cj - 3 * std::min(vdotr, 0.0) * rinv : 0.0);
          const double mj = mass[j];
          const double dwbar = 0.5 * (dwi + dwj);
          // grad_i W = dW/dr (x_i - x_j) / r
          const double f = mj * (Pi_rho2 * dwi + p_over_rho2[j] * dwj + visc * dwbar) * rinv;
          ax -= f * dx;
          ay -= f * dy;
          az -= f * dz;
          dudt += mj * (Pi_rho2 * dwi + 0.5 * visc * dwbar) * vdotr * rinv;
        }
        pairs += n_pairs;
        if (neighbours) (*neighbours)[slot[i]].assign(partners.begin(), partners.begin() + n_pairs);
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
