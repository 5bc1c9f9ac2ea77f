#include "sph.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <type_traits>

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

HydroParams HydroParams::from(const Parameters& p) {
  HydroParams h;
  h.gamma = p.real("Hydro", "gamma");
  h.neighbours = p.real("Hydro", "neighbours");
  h.neighbour_tolerance = p.real("Hydro", "neighbour_tolerance");
  h.min_h_over_softening = p.real("Hydro", "min_h_over_softening");
  h.alpha = p.real("Hydro", "alpha");
  h.beta = p.real("Hydro", "beta");
  h.eta2 = p.real("Hydro", "eta2");
  h.balsara = p.boolean("Hydro", "balsara");
  h.courant = p.real("Hydro", "courant");
  h.gather_signal_velocity = p.string("Hydro", "signal_velocity") == "gather";
  h.max_level_difference = static_cast<int>(p.integer("Hydro", "max_level_difference"));
  return h;
}

void SphForceTerms::resize(size_t n, bool balsara_switch) {
  p_over_rho2.resize(n);
  balsara.resize(balsara_switch ? n : 0);
}

void update_equation_of_state(const SphState& now, size_t first, size_t n, const double* divergence,
                              const double* curl, const double* omega, const HydroParams& prm, SphForceTerms& terms) {
  const double ggm1 = prm.gamma * (prm.gamma - 1);
#pragma omp parallel for schedule(static)
  for (size_t k = 0; k < n; ++k) {
    const size_t i = first + k;
    const double pressure = (prm.gamma - 1) * now.rho[i] * std::max(now.u[i], 0.0);
    terms.p_over_rho2[i] = pressure / (omega[k] * now.rho[i] * now.rho[i]);
    if (prm.balsara) {
      const double div = std::fabs(divergence[k]);
      const double denom = div + curl[k] + 1e-4 * ideal_gas_sound_speed(ggm1, now.u[i]) / std::max(now.h[i], 1e-300);
      terms.balsara[i] = denom > 0 ? div / denom : 1.0;
    }
  }
}

SphForceTerms equation_of_state(const SphState& now, const ParticleStore& p, const HydroParams& prm) {
  SphForceTerms terms;
  terms.resize(now.rho.size(), prm.balsara);
  update_equation_of_state(now, 0, now.rho.size(), p.velocity_divergence.data(), p.velocity_curl.data(),
                           p.grad_h_omega.data(), prm, terms);
  return terms;
}

namespace {

/// The walk the force pass and the pair lists share: for each group of targets one walk
/// gathers candidates, then body(i, candidates, partners, n) is called for each target i
/// with partners[0, n) the candidate slots of its pair neighbours, r < max(2 h_i, 2 h_j)
/// (near the faces of a periodic box a neighbour may fill several slots, one an image);
/// unless skip(members, candidates) says the group may be left out. Targets are
/// visited from several threads at once.
template <class Skip, class Body>
void walk_pair_neighbours(const ParticleStore& p, const SphNeighbours& trees, const std::vector<uint32_t>& active_gas,
                          const std::vector<double>& h, Skip&& skip, Body&& body) {
  const auto groups = sph_target_groups(trees.own(), active_gas);
#pragma omp parallel
  {
    SphCandidates candidates;
    std::vector<uint32_t> partners;
#pragma omp for schedule(dynamic, 2)
    for (size_t gi = 0; gi < groups.size(); ++gi) {
      const std::span<const uint32_t> members = groups[gi];
      double lo[3], hi[3], hmax = 0;
      bounding_box(p, members, lo, hi);
      for (uint32_t i : members) hmax = std::max(hmax, h[i]);
      trees.gather(lo, hi, Kernel::support * hmax, true, candidates);
      if (skip(members, candidates)) continue;
      // The candidates' supports from their smoothing lengths (own gas, then ghosts).
      for (size_t q = 0; q < candidates.n; ++q) candidates.support[q] = Kernel::support * h[candidates.index[q]];
      partners.resize(candidates.n);
      // Raw columns: the compiler cannot tell that the pair list does not alias them.
      const double *X = candidates.x.data(), *Y = candidates.y.data(), *Z = candidates.z.data(),
                   *HS = candidates.support.data();
      const uint32_t* J = candidates.index.data();
      const size_t n = candidates.n;
      for (uint32_t i : members) {
        const double c[3] = {p.pos[i][0], p.pos[i][1], p.pos[i][2]};
        const double Hi2 = (Kernel::support * h[i]) * (Kernel::support * h[i]);
        // The pairs without branches: whether a candidate is inside either kernel is
        // unpredictable.
        size_t n_pairs = 0;
        uint32_t* out = partners.data();
        for (size_t q = 0; q < n; ++q) {
          const double dx = c[0] - X[q], dy = c[1] - Y[q], dz = c[2] - Z[q];
          const double r2 = dx * dx + dy * dy + dz * dz;
          out[n_pairs] = uint32_t(q);
          n_pairs += (r2 < std::max(Hi2, HS[q] * HS[q])) & (J[q] != i);
        }
        body(i, candidates, partners, n_pairs);
      }
    }
  }
}

}  // namespace

HydroStats sph_forces(ParticleStore& p, const SphNeighbours& trees, const std::vector<uint32_t>& active_gas,
                      const HydroParams& prm, const Frame& frame, const SphState& now, const SphForceTerms& terms,
                      std::vector<uint32_t>* pair_counts, std::vector<Vec3>* hydro_acc) {
  const double vfac = frame.velocity_factor(), hubble_flow = frame.hubble_flow();
  std::vector<int32_t> slot;  // position of each target in active_gas, for `pair_counts`
  if (pair_counts) {
    pair_counts->assign(active_gas.size(), 0);
    slot.assign(p.count(type_gas), -1);
    for (size_t a = 0; a < active_gas.size(); ++a) slot[active_gas[a]] = static_cast<int32_t>(a);
  }
  const double* vel = packed_doubles(now.v);
  const double *hsm = now.h.data(), *rho = now.rho.data(), *u = now.u.data(), *balsara = terms.balsara.data(),
               *p_over_rho2 = terms.p_over_rho2.data();
  const double ggm1 = prm.gamma * (prm.gamma - 1);
  std::atomic<uint64_t> pairs{0};
  auto every_group = [](std::span<const uint32_t>, const SphCandidates&) { return false; };
  // The pair sums, compiled twice: with the Balsara factors and without (a factor of 1).
  auto sum_pairs = [&](auto with_balsara, uint32_t i, const SphCandidates& candidates,
                       const std::vector<uint32_t>& partners, size_t n_pairs) {
    constexpr bool kBalsara = decltype(with_balsara)::value;
    const double *X = candidates.x.data(), *Y = candidates.y.data(), *Z = candidates.z.data(),
                 *mass = candidates.mass.data();
    const uint32_t* index = candidates.index.data();
    const double c[3] = {p.pos[i][0], p.pos[i][1], p.pos[i][2]};
    const double hi_ = now.h[i], hinv_i = 1.0 / hi_, rhoi = now.rho[i];
    const double Hi2 = (Kernel::support * hi_) * (Kernel::support * hi_);
    const double Pi_rho2 = terms.p_over_rho2[i];
    const double ci = ideal_gas_sound_speed(ggm1, u[i]), bi = kBalsara ? terms.balsara[i] : 1.0;
    const double vix = now.v[i][0], viy = now.v[i][1], viz = now.v[i][2];
    const bool gather_vsig = prm.gather_signal_velocity;
    const double alpha = prm.alpha, beta = prm.beta, eta2 = prm.eta2;
    double ax = 0, ay = 0, az = 0, dudt = 0, vsig_max = 2 * ci;
    const uint32_t* J = partners.data();
    // Offsets are recomputed here: cheaper than storing them for every candidate.
#pragma omp simd reduction(+ : ax, ay, az, dudt) reduction(max : vsig_max)
    for (size_t q = 0; q < n_pairs; ++q) {
      const uint32_t s = J[q], j = index[s];
      const double dx = c[0] - X[s], dy = c[1] - Y[s], dz = c[2] - Z[s];
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double r = std::sqrt(r2), rinv = 1.0 / r;
      const double dwi = kernel_dw_hinv<Kernel>(r, hinv_i), dwj = kernel_dw_hinv<Kernel>(r, 1.0 / hsm[j]);
      const double vx = vfac * (vix - vel[3 * j]) + hubble_flow * dx;
      const double vy = vfac * (viy - vel[3 * j + 1]) + hubble_flow * dy;
      const double vz = vfac * (viz - vel[3 * j + 2]) + hubble_flow * dz;
      const double vdotr = vx * dx + vy * dy + vz * dz;
      const double cj = ideal_gas_sound_speed(ggm1, u[j]);
      // Viscosity only between approaching particles (mu = 0 otherwise).
      const double hbar = 0.5 * (hi_ + hsm[j]);
      const double mu = hbar * std::min(vdotr, 0.0) / (r2 + eta2 * hbar * hbar);
      const double visc_unswitched = (-alpha * 0.5 * (ci + cj) * mu + beta * mu * mu) / (0.5 * (rhoi + rho[j]));
      const double visc = kBalsara ? visc_unswitched * 0.5 * (bi + balsara[j]) : visc_unswitched;
      // Approaching pairs give v_sig = c_i + c_j - 3 v.r/r; with gather, only inside i's own kernel.
      const bool counts = !(vdotr < 0 && gather_vsig && r2 >= Hi2);
      vsig_max = std::max(vsig_max, counts ? ci + cj - 3 * std::min(vdotr, 0.0) * rinv : 0.0);
      const double mj = mass[s];
      const double dwbar = 0.5 * (dwi + dwj);
      // grad_i W = dW/dr (x_i - x_j) / r
      const double f = mj * (Pi_rho2 * dwi + p_over_rho2[j] * dwj + visc * dwbar) * rinv;
      ax -= f * dx;
      ay -= f * dy;
      az -= f * dz;
      dudt += mj * (Pi_rho2 * dwi + 0.5 * visc * dwbar) * vdotr * rinv;
    }
    pairs.fetch_add(n_pairs, std::memory_order_relaxed);
    if (pair_counts) (*pair_counts)[slot[i]] = uint32_t(n_pairs);
    p.acc[i] += Vec3(ax, ay, az);
    if (hydro_acc) (*hydro_acc)[i] = Vec3(ax, ay, az);
    p.internal_energy_rate[i] = dudt * vfac;
    p.signal_velocity[i] = vsig_max;
  };
  walk_pair_neighbours(p, trees, active_gas, now.h, every_group,
                       [&](uint32_t i, const SphCandidates& candidates, const std::vector<uint32_t>& partners,
                           size_t n_pairs) {
                         if (prm.balsara)
                           sum_pairs(std::true_type{}, i, candidates, partners, n_pairs);
                         else
                           sum_pairs(std::false_type{}, i, candidates, partners, n_pairs);
                       });
  HydroStats st;
  st.neighbour_pairs = pairs.load();
  return st;
}

void for_each_pair_list(const ParticleStore& p, const SphNeighbours& trees, const std::vector<uint32_t>& active_gas,
                        const std::vector<double>& h, const PairListVisitor& visitor) {
  auto skip = [&](std::span<const uint32_t> members, const SphCandidates& candidates) {
    if (!visitor.skip_group) return false;
    thread_local std::vector<uint32_t> indices;
    indices.assign(candidates.index.begin(), candidates.index.begin() + long(candidates.n));
    return visitor.skip_group(members, indices);
  };
  walk_pair_neighbours(p, trees, active_gas, h, skip, [&](uint32_t i, const SphCandidates& candidates,
                                                          std::vector<uint32_t>& partners, size_t n_pairs) {
    for (size_t q = 0; q < n_pairs; ++q) partners[q] = candidates.index[partners[q]];
    visitor.visit(i, partners.data(), n_pairs);
  });
}

double sph_courant_timestep(const ParticleStore& p, size_t i, const HydroParams& prm) {
  const double v = p.signal_velocity[i];
  if (!(v > 0)) return HUGE_VAL;
  return prm.courant * Kernel::support * p.smoothing_length[i] / v;
}

}  // namespace protogal
