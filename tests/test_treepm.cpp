// TreePM gravity in a periodic box (issue 16; docs/physics.md#treepm) against an Ewald sum:
// the exact periodic force of point masses in a neutralising background.
#include <gsl/gsl_rng.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>

#include "gravity.hpp"
#include "placement.hpp"
#include "test_util.hpp"

using namespace protogal;

namespace {

constexpr double kBox = 1.0;

/// Ewald's Fourier sum over |h_i| <= 5 (exp(-k^2 / 4 alpha^2) < 1e-17 beyond): for each mode
/// f(k, 4 pi / L^3 exp(-k^2 / 4 alpha^2) / k^2, C, S), with the structure factors C and S the
/// sums of m_j cos(k.x_j) and m_j sin(k.x_j).
template <class F>
void ewald_modes(const ParticleStore& p, double alpha, F&& f) {
  const double L = kBox;
  for (int hx = -5; hx <= 5; ++hx)
    for (int hy = -5; hy <= 5; ++hy)
      for (int hz = -5; hz <= 5; ++hz) {
        if (hx == 0 && hy == 0 && hz == 0) continue;
        const Vec3 k = 2 * M_PI / L * Vec3(hx, hy, hz);
        const double fac = 4 * M_PI / (L * L * L) * std::exp(-k.squaredNorm() / (4 * alpha * alpha)) / k.squaredNorm();
        double sc = 0, ss = 0;
        for (size_t j = 0; j < p.size(); ++j) {
          sc += p.mass[j] * std::cos(k.dot(p.pos[j]));
          ss += p.mass[j] * std::sin(k.dot(p.pos[j]));
        }
        f(k, fac, sc, ss);
      }
}

/// Ewald's periodic acceleration (G = 1) of every particle, alpha = 2.5 / L: the real-space
/// sum over the nearest image and its 26 neighbours (the next lie 1.5 L away: erfc(3.75) =
/// 1e-7) and the Fourier sum over |h_i| <= 5 (exp(-k^2 / 4 alpha^2) < 1e-17 beyond).
std::vector<Vec3> ewald(const ParticleStore& p) {
  const double alpha = 2.5 / kBox, L = kBox;
  const size_t n = p.size();
  std::vector<Vec3> acc(n, Vec3::Zero());
  ewald_modes(p, alpha, [&](const Vec3& k, double fac, double sc, double ss) {
    // sum_j m_j sin(k.(x_i - x_j)) = sin(k.x_i) C - cos(k.x_i) S
    for (size_t i = 0; i < n; ++i) {
      const double ph = k.dot(p.pos[i]);
      acc[i] -= fac * (std::sin(ph) * sc - std::cos(ph) * ss) * k;
    }
  });
#pragma omp parallel for schedule(dynamic, 8)
  for (size_t i = 0; i < n; ++i) {
    Vec3 a = Vec3::Zero();
    for (size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      Vec3 d0 = p.pos[i] - p.pos[j];
      for (int d = 0; d < 3; ++d) d0[d] -= L * std::nearbyint(d0[d] / L);
      for (int nx = -1; nx <= 1; ++nx)
        for (int ny = -1; ny <= 1; ++ny)
          for (int nz = -1; nz <= 1; ++nz) {
            const Vec3 d = d0 + L * Vec3(nx, ny, nz);
            const double r = d.norm();
            const double f = (std::erfc(alpha * r) + 2 * alpha * r / std::sqrt(M_PI) * std::exp(-alpha * alpha * r * r)) /
                             (r * r * r);
            a -= p.mass[j] * f * d;
          }
    }
    acc[i] += a;
  }
  return acc;
}

/// Ewald's periodic potential (G = 1) of every particle in the neutralising background, the
/// particle's own images in and its own point-mass term out, as the simulator reports it:
/// psi(r) = sum_n erfc(alpha |r + nL|) / |r + nL| + (4 pi / L^3) sum_k exp(-k^2 / 4 alpha^2)
/// cos(k.r) / k^2 - pi / (alpha^2 L^3), phi_i = -sum_j m_j psi(r_ij), and for j = i the
/// n = 0 term replaced by -2 alpha / sqrt(pi). Its mean over the box is zero.
std::vector<double> ewald_potential(const ParticleStore& p) {
  const double alpha = 2.5 / kBox, L = kBox;
  const size_t n = p.size();
  double total_mass = 0;
  for (double m : p.mass) total_mass += m;
  std::vector<double> psi_sum(n, -M_PI / (alpha * alpha * L * L * L) * total_mass);
  ewald_modes(p, alpha, [&](const Vec3& k, double fac, double sc, double ss) {
    // sum_j m_j cos(k.(x_i - x_j)) = cos(k.x_i) C + sin(k.x_i) S
    for (size_t i = 0; i < n; ++i) {
      const double ph = k.dot(p.pos[i]);
      psi_sum[i] += fac * (std::cos(ph) * sc + std::sin(ph) * ss);
    }
  });
  std::vector<double> phi(n);
#pragma omp parallel for schedule(dynamic, 8)
  for (size_t i = 0; i < n; ++i) {
    double s = psi_sum[i] - 2 * alpha / std::sqrt(M_PI) * p.mass[i];
    for (size_t j = 0; j < n; ++j) {
      Vec3 d0 = p.pos[i] - p.pos[j];
      for (int d = 0; d < 3; ++d) d0[d] -= L * std::nearbyint(d0[d] / L);
      for (int nx = -1; nx <= 1; ++nx)
        for (int ny = -1; ny <= 1; ++ny)
          for (int nz = -1; nz <= 1; ++nz) {
            if (j == i && nx == 0 && ny == 0 && nz == 0) continue;
            const double r = (d0 + L * Vec3(nx, ny, nz)).norm();
            s += p.mass[j] * std::erfc(alpha * r) / r;
          }
    }
    phi[i] = -s;
  }
  return phi;
}

ParticleStore random_box(size_t n, unsigned long seed, double clustered_fraction) {
  ParticleStore p;
  p.resize(n, 0);
  Rng rng(seed);
  const size_t nc = size_t(clustered_fraction * double(n));
  for (size_t i = 0; i < n; ++i) {
    p.type[i] = type_dm;
    p.softening_class[i] = type_dm;
    p.id[i] = i + 1;
    p.mass[i] = 1.0 / double(n);
    if (i < nc) {  // a Plummer sphere of scale 0.04 L, off centre and across a face of the box
      const double u = gsl_rng_uniform_pos(rng.get());
      const double r = 0.04 / std::sqrt(std::pow(u, -2.0 / 3.0) - 1);
      Vec3 x = Vec3(0.95, 0.3, 0.6) + std::min(r, 0.4) * random_direction(rng.get());
      for (int d = 0; d < 3; ++d) x[d] -= kBox * std::floor(x[d] / kBox);
      p.pos[i] = x;
    } else {
      p.pos[i] = Vec3(gsl_rng_uniform(rng.get()), gsl_rng_uniform(rng.get()), gsl_rng_uniform(rng.get())) * kBox;
    }
  }
  return p;
}

/// Percentiles of |a - a_ewald| / |a_ewald| for TreePM at the default settings.
/// TreePM accelerations and potentials (G = 1) of every particle of p.
void treepm(ParticleStore& p, int mesh, double theta = 0.5, double split = GravityParams{}.pm_split_cells) {
  GravityParams gp;
  gp.pm_split_cells = split;
  gp.G = 1;
  gp.theta = theta;
  gp.softening.fill(1e-5);  // point masses, as in the Ewald sum (no pair comes this close)
  gp.pm_mesh = mesh;
  Gravity g(gp);
  g.set_periodic(kBox);
  Octree tree;
  g.build_tree(tree, p, gp.static_frame());
  std::vector<uint32_t> all(p.size());
  std::iota(all.begin(), all.end(), 0u);
  g.compute(p, tree, all, false);
}

std::pair<double, double> treepm_errors(ParticleStore p, const std::vector<Vec3>& ref, int mesh, double theta = 0.5,
                                       double split = GravityParams{}.pm_split_cells) {
  treepm(p, mesh, theta, split);
  std::vector<double> err(p.size());
  for (size_t i = 0; i < p.size(); ++i) err[i] = (p.acc[i] - ref[i]).norm() / ref[i].norm();
  std::sort(err.begin(), err.end());
  return {err[err.size() / 2], err[size_t(0.99 * double(err.size()))]};
}

}  // namespace

TEST(TreePm, RandomAndClusteredBoxesAgainstEwald) {
  // Default settings (pm_mesh 64, TSC, r_s = 1.5 cells, r_cut = 4.5 r_s, theta = 0.5): p99 of
  // the relative error at most 5e-3 (issue 16). Measured: 3.5e-3 (random), 1.1e-3 (half in a
  // Plummer sphere across a face); PROTOGAL_TREEPM_TABLE=1 prints the table of
  // docs/physics.md#treepm.
  for (double clustered : {0.0, 0.5}) {
    const ParticleStore p = random_box(1000, 11, clustered);
    const auto ref = ewald(p);
    const auto [median, p99] = treepm_errors(p, ref, 64);
    std::printf("clustered fraction %.1f: median %.3g, p99 %.3g\n", clustered, median, p99);
    if (std::getenv("PROTOGAL_TREEPM_TABLE"))  // the table of docs/physics.md#treepm
      for (int mesh : {32, 64, 128})
        for (double split : {1.25, 1.5, 2.0}) {
          const auto [m2, p2] = treepm_errors(p, ref, mesh, 0.5, split);
          std::printf("  mesh %d split %.2f cells: median %.3g, p99 %.3g\n", mesh, split, m2, p2);
        }
    EXPECT_LT(p99, 5e-3) << "clustered fraction " << clustered;
  }
}

TEST(TreePm, PotentialAgainstEwaldWhateverTheMesh) {
  // The potential in Ewald's convention (zero mean over the box). Without the neutralising
  // background's term 4 pi G rho_mean r_s^2 it was off by that constant, which grows as the
  // mesh coarsens: mean offsets of -1.5e-3 (mesh 64) and -5.9e-3 (mesh 32) of the rms of
  // phi_Ewald. Measured with it, |phi - phi_Ewald| over that rms: p99 3.3e-4 and 3.4e-4,
  // mean offsets -4.6e-6 and 5e-7.
  ParticleStore p = random_box(1000, 11, 0.5);
  const std::vector<double> ref = ewald_potential(p);
  double rms = 0;
  for (double v : ref) rms += v * v;
  rms = std::sqrt(rms / double(ref.size()));
  for (int mesh : {32, 64}) {
    treepm(p, mesh);
    std::vector<double> err(p.size());
    double offset = 0;
    for (size_t i = 0; i < p.size(); ++i) {
      err[i] = std::fabs(p.pot[i] - ref[i]) / rms;
      offset += (p.pot[i] - ref[i]) / rms / double(p.size());
    }
    std::sort(err.begin(), err.end());
    const double p99 = err[size_t(0.99 * double(err.size()))];
    std::printf("mesh %d: potential p99 %.3g, mean offset %.3g of the rms %.4g\n", mesh, p99, offset, rms);
    EXPECT_LT(p99, 2e-3) << "mesh " << mesh;
    EXPECT_LT(std::fabs(offset), 1e-3) << "mesh " << mesh;
  }
}

TEST(TreePm, ForceIsPeriodicAndMomentumFree) {
  // Moving every particle by the same vector (through the faces) changes no force, and the
  // forces sum to zero as the box has no outside.
  ParticleStore p = random_box(500, 5, 0.5);
  GravityParams gp;
  gp.G = 1;
  gp.softening.fill(1e-4);
  Gravity g(gp);
  g.set_periodic(kBox);
  std::vector<uint32_t> all(p.size());
  std::iota(all.begin(), all.end(), 0u);
  Octree tree;
  g.build_tree(tree, p, gp.static_frame());
  g.compute(p, tree, all, false);
  const std::vector<Vec3> a0 = p.acc;
  Vec3 total = Vec3::Zero();
  double scale = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    total += p.mass[i] * a0[i];
    scale += p.mass[i] * a0[i].norm();
  }
  EXPECT_LT(total.norm(), 2e-3 * scale);
  const Vec3 shift(0.37, -0.81, 0.55);
  for (auto& x : p.pos) {
    x += shift;
    for (int d = 0; d < 3; ++d) x[d] -= kBox * std::floor(x[d] / kBox);
  }
  g.build_tree(tree, p, gp.static_frame());
  g.compute(p, tree, all, false);
  std::vector<double> diff(p.size());
  for (size_t i = 0; i < p.size(); ++i) diff[i] = (p.acc[i] - a0[i]).norm() / a0[i].norm();
  std::sort(diff.begin(), diff.end());
  EXPECT_LT(diff[size_t(0.99 * double(diff.size()))], 5e-3);
}
