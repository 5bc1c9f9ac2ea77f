#include "sph_density.hpp"

#include <algorithm>
#include <cmath>

#include "kernel.hpp"

namespace protogal {

namespace {

using Kernel = CubicSplineKernel;

constexpr int kSphGroup = 32;   // targets sharing one tree walk
constexpr double kReach = 1.1;  // candidates gathered to 1.1 x the support, so h may grow 10% without a new walk

/// Neighbours of one target as columns (so the sums over them vectorise): offsets
/// x_j - x_i, distance, mass and index (SphNeighbours); the first `n` entries are in use.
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

// ---- Stage 1: gather. A group's candidates from one walk; each target's neighbours from them.

class NeighbourGather {
 public:
  explicit NeighbourGather(const SphNeighbours& trees) : trees_(trees) {}

  /// The candidates within `radius` of the group's bounding box (absolute positions, at
  /// their images near the group in a periodic box).
  void collect(const double lo[3], const double hi[3], double radius, NeighbourColumns& nb) {
    group_radius_ = radius;
    trees_.gather(lo, hi, radius, false, candidates_);
    nb.reserve(candidates_.n);
  }

  /// The neighbours of c within `radius` into `nb`: from the group's candidates while they
  /// reach that far (kept without a branch: whether a candidate is inside is
  /// unpredictable), else from a walk of their own.
  void around(const double c[3], double radius, NeighbourColumns& nb) const {
    nb.n = 0;
    if (radius <= group_radius_) {
      const double r2max = radius * radius;
      const double *CX = candidates_.x.data(), *CY = candidates_.y.data(), *CZ = candidates_.z.data(),
                   *CM = candidates_.mass.data();
      const uint32_t* CJ = candidates_.index.data();
      double *NX = nb.dx.data(), *NY = nb.dy.data(), *NZ = nb.dz.data(), *NM = nb.m.data();
      uint32_t* NJ = nb.j.data();
      size_t n = 0;
      for (size_t q = 0; q < candidates_.n; ++q) {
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
      trees_.in_ball(c, radius, [&](uint32_t j, double, const double* d, double m) { nb.push(d[0], d[1], d[2], m, j); });
    }
    nb.set_distances();
  }

  double group_radius() const { return group_radius_; }

 private:
  const SphNeighbours& trees_;
  SphCandidates candidates_;
  double group_radius_ = 0;
};

// ---- Stage 2: the smoothing length.

/// rho(h) and d rho/dh from cached neighbours (self included at r = 0).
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

struct SmoothingLength {
  double h = 0;
  DensitySum sum;
  int iterations = 0;
  bool converged = false;
};

/// h with N_eff(h) = N_ngb for a particle of mass mi at c, starting from `h`: Newton's
/// iteration, safeguarded by bisection once bracketed, never below h_min (where the floor
/// already holds more than N_ngb neighbours it is kept). `nb` holds the neighbours at the end.
SmoothingLength solve_smoothing_length(const NeighbourGather& gather, const double c[3], double mi, double h,
                                       double h_min, const SphDensityParams& prm, NeighbourColumns& nb) {
  double cached_radius = std::min(gather.group_radius(), kReach * Kernel::support * h);
  gather.around(c, cached_radius, nb);
  double lo_h = 0, hi_h = HUGE_VAL;
  SmoothingLength out;
  int it = 0;
  for (; it < 100; ++it) {
    if (Kernel::support * h > cached_radius) {
      cached_radius = kReach * Kernel::support * h;
      gather.around(c, cached_radius, nb);
    }
    const DensitySum s = density_sum(nb, h);
    const double f = neighbour_number(s.rho, h, mi) - prm.neighbours;
    if (std::fabs(f) <= prm.neighbour_tolerance * prm.neighbours || (h <= h_min && f > 0)) {
      out.converged = true;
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
      out.converged = true;
      break;
    }
    h = std::max(hn, h_min);
  }
  out.h = h;
  out.iterations = it + 1;
  out.sum = density_sum(nb, h);
  return out;
}

// ---- Stage 3: velocity derivatives.

struct VelocityDerivatives {
  double div = 0, curl = 0;
};

/// div v and |curl v| at particle i (physical, grad-h corrected) from its neighbours, with
/// the predicted velocities: grad_i W = dW/dr (x_i - x_j) / r, zero beyond the support and
/// for i itself.
VelocityDerivatives velocity_derivatives(const NeighbourColumns& nb, double h, double omega, double rho,
                                         const double* vel, uint32_t i, const Frame& frame) {
  const double vfac = frame.velocity_factor(), hubble_flow = frame.hubble_flow();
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
  const double norm = vfac / (omega * rho);
  return {div * norm, std::sqrt(curl_x * curl_x + curl_y * curl_y + curl_z * curl_z) * norm};
}

}  // namespace

double starting_smoothing_length(const ParticleStore& p, size_t n_gas, double neighbours) {
  Vec3 lo = p.pos[0], hi = p.pos[0];
  double m = 0;
  for (size_t i = 0; i < n_gas; ++i) {
    lo = lo.cwiseMin(p.pos[i]);
    hi = hi.cwiseMax(p.pos[i]);
    m += p.mass[i];
  }
  const double vol = std::max((hi - lo).prod(), 1e-300);
  return std::cbrt(3.0 * neighbours * (m / double(std::max<size_t>(n_gas, 1))) / (4 * M_PI * m / vol)) /
         Kernel::support;
}

void SphState::resize(size_t n) {
  v.resize(n);
  for (auto* a : scalars()) a->resize(n);
}

void SphState::reserve(size_t n) {
  v.reserve(n);
  for (auto* a : scalars()) a->reserve(n);
}

SphTargetGroups sph_target_groups(const Octree& tree, const std::vector<uint32_t>& active_gas) {
  // Flags by store index: the tree's inverse order would cost 4 bytes a particle at the
  // peak of a step (the force pass).
  std::vector<uint8_t> listed(tree.size(), 0);
  for (uint32_t i : active_gas) listed[i] = 1;
  const auto& order = tree.order();
  SphTargetGroups groups;
  groups.members.reserve(active_gas.size());
  for (uint32_t g : tree.groups(kSphGroup)) {
    const OctreeNode& nd = tree.nodes()[g];
    for (uint32_t k = nd.begin; k < nd.end(); ++k)
      if (listed[order[k]]) groups.members.push_back(order[k]);
    if (groups.members.size() > groups.start.back()) groups.start.push_back(uint32_t(groups.members.size()));
  }
  return groups;
}

void bounding_box(const ParticleStore& p, std::span<const uint32_t> members, double lo[3], double hi[3]) {
  for (int d = 0; d < 3; ++d) { lo[d] = HUGE_VAL; hi[d] = -HUGE_VAL; }
  for (uint32_t i : members)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], p.pos[i][d]);
      hi[d] = std::max(hi[d], p.pos[i][d]);
    }
}

HydroStats sph_density(ParticleStore& p, Octree& tree, const std::vector<uint32_t>& active_gas,
                       const SphDensityParams& prm, const Frame& frame, SphState& now, const Octree* ghosts) {
  const size_t n_gas = p.count(type_gas);
  const double h_min = prm.min_h_over_softening * frame.softening[type_gas];
  uint64_t iterations = 0, failures = 0;
  // Supports used by the walk: other particles' predicted h (only the targets' change here).
  std::vector<double> support(n_gas);
  for (size_t i = 0; i < n_gas; ++i) support[i] = Kernel::support * now.h[i];
  tree.set_sph_support(support, n_gas);
  const double h_start = starting_smoothing_length(p, n_gas, prm.neighbours);
  const auto groups = sph_target_groups(tree, active_gas);
  const double* vel = packed_doubles(now.v);
  const SphNeighbours trees(tree, ghosts, uint32_t(n_gas));

#pragma omp parallel reduction(+ : iterations, failures)
  {
    NeighbourGather gather(trees);
    NeighbourColumns nb;
#pragma omp for schedule(dynamic, 2)
    for (size_t gi = 0; gi < groups.size(); ++gi) {
      const std::span<const uint32_t> members = groups[gi];
      double lo[3], hi[3], hmax = 0;
      bounding_box(p, members, lo, hi);
      for (uint32_t i : members) hmax = std::max(hmax, now.h[i] > 0 ? now.h[i] : h_start);
      gather.collect(lo, hi, kReach * Kernel::support * hmax, nb);
      for (uint32_t i : members) {
        const double c[3] = {p.pos[i][0], p.pos[i][1], p.pos[i][2]};
        const SmoothingLength sl =
            solve_smoothing_length(gather, c, p.mass[i], now.h[i] > 0 ? now.h[i] : h_start, h_min, prm, nb);
        iterations += sl.iterations;
        if (!sl.converged) ++failures;
        const double h = sl.h, rho = sl.sum.rho;
        const double omega = 1.0 + h / (3.0 * rho) * sl.sum.drho_dh;
        const VelocityDerivatives d = velocity_derivatives(nb, h, omega, rho, vel, i, frame);
        p.density[i] = rho;
        p.smoothing_length[i] = h;
        p.grad_h_omega[i] = omega;
        p.velocity_divergence[i] = d.div;
        p.velocity_curl[i] = d.curl;
        now.rho[i] = rho;
        now.h[i] = h;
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

}  // namespace protogal
