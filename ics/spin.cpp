#include "spin.hpp"

#include <cmath>
#include <numeric>

#include "error.hpp"
#include "gravity.hpp"
#include "gravity_direct.hpp"
#include "log.hpp"
#include "softening.hpp"

namespace protogal {

namespace {

/// Everything lambda(omega) needs: with w = z x (r - r_cm) and v relative to the
/// centre-of-mass velocity, J(omega) = J0 + omega S and E(omega) = E0 + omega A + omega^2 B / 2.
struct SpinSums {
  double M = 0, E0 = 0, A = 0, B = 0;
  Vec3 J0 = Vec3::Zero(), S = Vec3::Zero();
  double lambda(double omega, double G) const {
    const double E = E0 + omega * A + 0.5 * omega * omega * B;
    return (J0 + omega * S).norm() * std::sqrt(std::fabs(E)) / (G * std::pow(M, 2.5));
  }
  double energy(double omega) const { return E0 + omega * A + 0.5 * omega * omega * B; }
};

// Direct sums are exact and take about a second at this size; beyond it they grow as N^2
// (hours at 10^6 particles), and the tree takes over.
constexpr size_t kDirectSumLimit = 30000;

/// Every particle's potential: by direct summation, or for large sets by the tree gravity
/// at theta = 0.5 with quadrupoles (lambda then within 10^-3 of the direct sums' value,
/// CdmSphere.LargeSpheresSpinThroughTheTree).
std::vector<double> potentials(const ParticleStore& p, double G, double eps_gas, double eps_dm) {
  const size_t n = p.size();
  std::vector<uint32_t> all(n);
  std::iota(all.begin(), all.end(), 0u);
  if (n <= kDirectSumLimit) {
    std::vector<double> support(n);
    for (size_t i = 0; i < n; ++i) support[i] = kSplineSupportPerPlummer * (p.type[i] == type_gas ? eps_gas : eps_dm);
    std::vector<Vec3> acc;
    std::vector<double> pot;
    gravity_direct(p.pos, p.mass, support, G, all, acc, pot);
    return pot;
  }
  ParticleStore points;  // positions and masses, in two softening classes
  points.resize(n, 0);
  points.pos = p.pos;
  points.mass = p.mass;
  for (size_t i = 0; i < n; ++i) {
    points.type[i] = type_dm;
    points.softening_class[i] = p.type[i] == type_gas ? 0 : 1;
  }
  GravityParams gp;
  gp.G = G;
  gp.theta = 0.5;
  gp.softening[0] = eps_gas;
  gp.softening[1] = eps_dm;
  Gravity gravity(gp);
  Octree tree;
  gravity.build_tree(tree, points, gp.static_frame());
  gravity.compute(points, tree, all, false);
  return std::move(points.pot);
}

SpinSums spin_sums(const ParticleStore& p, double G, double eps_gas, double eps_dm) {
  const size_t n = p.size();
  const std::vector<double> pot = potentials(p, G, eps_gas, eps_dm);
  SpinSums s;
  Vec3 com = Vec3::Zero(), vcom = Vec3::Zero();
  for (size_t i = 0; i < n; ++i) {
    s.M += p.mass[i];
    com += p.mass[i] * p.pos[i];
    vcom += p.mass[i] * p.vel[i];
  }
  com /= s.M;
  vcom /= s.M;
  const Vec3 z(0, 0, 1);
  for (size_t i = 0; i < n; ++i) {
    const double m = p.mass[i];
    const Vec3 r = p.pos[i] - com, v = p.vel[i] - vcom, w = z.cross(r);
    s.J0 += m * r.cross(v);
    s.S += m * r.cross(w);
    s.E0 += m * (0.5 * v.squaredNorm() + 0.5 * pot[i]);
    s.A += m * v.dot(w);
    s.B += m * w.squaredNorm();
    if (p.type[i] == type_gas) s.E0 += m * p.internal_energy[i];
  }
  return s;
}

}  // namespace

double spin_parameter(const ParticleStore& p, double G, double eps_gas, double eps_dm) {
  return spin_sums(p, G, eps_gas, eps_dm).lambda(0, G);
}

SolidBodySpin solid_body_spin(const ParticleStore& p, double lambda, double G, double eps_gas, double eps_dm) {
  const SpinSums s = spin_sums(p, G, eps_gas, eps_dm);
  if (lambda <= 0) return {0, s.lambda(0, G)};
  if (!(s.E0 < 0)) throw InputError(log::format("the particle set is unbound (E = %g): no spin parameter", s.E0));
  if (lambda <= s.lambda(0, G)) return {0, s.lambda(0, G)};
  // Scan up to the rotation that unbinds the set (E(omega) = 0), then bisect the first crossing.
  const double omega_unbind = (-s.A + std::sqrt(s.A * s.A - 2 * s.B * s.E0)) / s.B;
  const int steps = 2000;
  double lo = 0;
  for (int k = 1; k <= steps; ++k) {
    double hi = omega_unbind * k / steps;
    if (s.lambda(hi, G) >= lambda) {
      for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (lo + hi);
        (s.lambda(mid, G) < lambda ? lo : hi) = mid;
      }
      const double omega = 0.5 * (lo + hi);
      return {omega, s.lambda(omega, G)};
    }
    lo = omega_unbind * k / steps;
  }
  double best = 0;
  for (int k = 0; k <= steps; ++k) best = std::max(best, s.lambda(omega_unbind * k / steps, G));
  throw InputError(log::format("spin parameter %g cannot be reached by solid-body rotation (at most %.4f)", lambda, best));
}

}  // namespace protogal
