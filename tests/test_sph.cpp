// SPH: kernel normalisation and gradient, density and neighbour numbers on a lattice, the
// grouped neighbour walk against brute force, div v and curl v against analytic flows with
// their order of convergence, and conservation of momentum and energy by one force
// evaluation (to rounding); in a periodic box the same against minimum-image sums, through
// the faces and for kernels wider than half the box.
#include <gtest/gtest.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <algorithm>
#include <iterator>
#include <numeric>

#include "hydro/sph.hpp"
#include "kernel.hpp"
#include "test_util.hpp"

using namespace protogal;

namespace {

/// Gas-only store; the SPH state "now" is the store's own (everyone synchronised).
struct GasSetup {
  ParticleStore p;
  Octree tree;
  SphState now;
  SphForceTerms terms;  ///< of the last forces()
  HydroParams prm;
  std::vector<uint32_t> all;
  double box = 0;  ///< periodic side (0: isolated)

  explicit GasSetup(std::vector<Vec3> pos, double mass) {
    const size_t n = pos.size();
    p.resize(n, n);
    for (size_t i = 0; i < n; ++i) {
      p.type[i] = type_gas;
      p.id[i] = i + 1;
      p.mass[i] = mass;
      p.pos[i] = pos[i];
      p.internal_energy[i] = 1.0;
    }
    all.resize(n);
    std::iota(all.begin(), all.end(), 0u);
    now.resize(n);
  }
  void sync_now() {
    for (size_t i = 0; i < p.size(); ++i) {
      now.v[i] = p.vel[i];
      now.u[i] = p.internal_energy[i];
      now.rho[i] = p.density[i];
      now.h[i] = p.smoothing_length[i];
    }
  }
  void density() {
    tree.build(p.pos, p.mass, std::vector<double>(p.size(), 0.01), 8);
    tree.set_period(box);
    sync_now();
    sph_density(p, tree, all, prm, Frame{}, now);
    sync_now();
  }
  void forces() {
    for (auto& a : p.acc) a = Vec3::Zero();
    terms = equation_of_state(now, p, prm);
    sph_forces(p, tree, all, prm, Frame{}, now, terms);
  }
};

std::vector<Vec3> lattice(int n, double spacing) {
  std::vector<Vec3> pos;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) pos.emplace_back(i * spacing, j * spacing, k * spacing);
  return pos;
}

/// The force pass's pair neighbours of every particle, from for_each_pair_list, after the
/// force pass has run: its own pair counts must be the lists' lengths.
std::vector<std::vector<uint32_t>> pair_lists_checked(GasSetup& g) {
  std::vector<uint32_t> counts;
  sph_forces(g.p, g.tree, g.all, g.prm, Frame{}, g.now, equation_of_state(g.now, g.p, g.prm), &counts);
  std::vector<std::vector<uint32_t>> lists(g.p.size());
  PairListVisitor keep;
  keep.visit = [&](uint32_t i, const uint32_t* list, size_t n) { lists[i].assign(list, list + n); };
  for_each_pair_list(g.p, g.tree, g.all, g.now.h, keep);
  size_t differ = 0;
  for (size_t a = 0; a < g.all.size(); ++a) differ += counts[a] != lists[g.all[a]].size();
  EXPECT_EQ(differ, 0u) << "the force pass summed other pairs than the lists hold";
  return lists;
}

}  // namespace

TEST(Kernel, NormalisedWithConsistentDerivatives) {
  gsl_integration_workspace* ws = gsl_integration_workspace_alloc(1000);
  gsl_function f;
  f.function = [](double r, void*) { return 4 * M_PI * r * r * kernel_w<CubicSplineKernel>(r, 0.7); };
  f.params = nullptr;
  double integral, err;
  gsl_integration_qags(&f, 0, 2 * 0.7, 1e-13, 1e-13, 1000, ws, &integral, &err);
  gsl_integration_workspace_free(ws);
  EXPECT_REL_NEAR(integral, 1.0, 1e-10);
  for (double r = 0.01; r < 1.45; r += 0.037) {
    const double h = 0.7, d = 1e-6;
    const double num = (kernel_w<CubicSplineKernel>(r + d, h) - kernel_w<CubicSplineKernel>(r - d, h)) / (2 * d);
    EXPECT_NEAR(kernel_dw<CubicSplineKernel>(r, h), num, 1e-7) << "r = " << r;
    const double numh = (kernel_w<CubicSplineKernel>(r, h + d) - kernel_w<CubicSplineKernel>(r, h - d)) / (2 * d);
    EXPECT_NEAR(kernel_dwdh<CubicSplineKernel>(r, h), numh, 1e-7) << "r = " << r;
  }
  EXPECT_EQ(kernel_w<CubicSplineKernel>(1.4, 0.7), 0.0);
}

TEST(Sph, LatticeDensityAndNeighbourNumbers) {
  // A 20^3 cubic lattice of spacing 0.1 and particle mass 1e-3: rho = 1. Particles at least
  // 2h from the edges see the full lattice.
  for (double ngb : {32.0, 64.0}) {
    GasSetup g(lattice(20, 0.1), 1e-3);
    g.prm.neighbours = ngb;
    g.density();
    int checked = 0;
    for (size_t i = 0; i < g.p.size(); ++i) {
      const Vec3& x = g.p.pos[i];
      const double H = 2 * g.p.smoothing_length[i];
      if ((x.array() < H).any() || (x.array() > 1.9 - H).any()) continue;
      ++checked;
      EXPECT_REL_NEAR(g.p.density[i], 1.0, 0.01) << "N_ngb " << ngb << " particle " << i;
      const double neff = 4 * M_PI / 3 * H * H * H * g.p.density[i] / g.p.mass[i];
      EXPECT_REL_NEAR(neff, ngb, 1.01 * g.prm.neighbour_tolerance);
      EXPECT_NEAR(g.p.grad_h_omega[i], 1.0, 0.05);
    }
    EXPECT_GT(checked, 100);
  }
}

TEST(Sph, ForcesConserveMomentumAndEnergyToRounding) {
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 3);
  std::vector<Vec3> pos(3000);
  for (auto& x : pos) x = Vec3(gsl_rng_uniform(rng), gsl_rng_uniform(rng), gsl_rng_uniform(rng));
  GasSetup g(pos, 1.0 / 3000);
  for (size_t i = 0; i < g.p.size(); ++i) {
    g.p.vel[i] = Vec3(gsl_ran_gaussian(rng, 1), gsl_ran_gaussian(rng, 1), gsl_ran_gaussian(rng, 1));
    g.p.internal_energy[i] = 0.5 + gsl_rng_uniform(rng);
  }
  gsl_rng_free(rng);
  g.prm.balsara = true;
  g.density();
  g.forces();
  Vec3 momentum = Vec3::Zero();
  double power = 0, scale_p = 0, scale_e = 0;
  for (size_t i = 0; i < g.p.size(); ++i) {
    const double m = g.p.mass[i];
    momentum += m * g.p.acc[i];
    scale_p += m * g.p.acc[i].norm();
    power += m * (g.p.vel[i].dot(g.p.acc[i]) + g.p.internal_energy_rate[i]);
    scale_e += m * (std::fabs(g.p.vel[i].dot(g.p.acc[i])) + std::fabs(g.p.internal_energy_rate[i]));
  }
  EXPECT_LT(momentum.norm() / scale_p, 1e-14);
  EXPECT_LT(std::fabs(power) / scale_e, 1e-14);
}

namespace {

/// Velocity divergence and |curl| of `field` measured by the density pass on an n^3 lattice
/// filling the unit cube (mass 1/n^3: rho = 1), against their exact values, over the
/// particles at least one kernel support from the faces: the RMS errors of both.
struct DerivativeErrors {
  double div = 0, curl = 0;
  int checked = 0;
};

template <class Field, class Div, class Curl>
DerivativeErrors derivative_errors(int n, Field&& field, Div&& div, Curl&& curl) {
  GasSetup g(lattice(n, 1.0 / n), 1.0 / (double(n) * n * n));
  for (size_t i = 0; i < g.p.size(); ++i) g.p.vel[i] = field(g.p.pos[i]);
  g.density();
  DerivativeErrors e;
  for (size_t i = 0; i < g.p.size(); ++i) {
    const Vec3& x = g.p.pos[i];
    const double H = 2 * g.p.smoothing_length[i];
    if ((x.array() < H).any() || (x.array() > (n - 1.0) / n - H).any()) continue;
    ++e.checked;
    e.div += std::pow(g.p.velocity_divergence[i] - div(x), 2);
    e.curl += std::pow(g.p.velocity_curl[i] - curl(x), 2);
  }
  e.div = std::sqrt(e.div / e.checked);
  e.curl = std::sqrt(e.curl / e.checked);
  return e;
}

}  // namespace

TEST(Sph, VelocityDerivativesOfLinearFields) {
  // Linear flows: a general one, a shear and a solid-body rotation, whose div v and curl v
  // are constants. Measured RMS errors on the 24^3 lattice (N_ngb 64) are below 1e-9 of the
  // exact values: the lattice's symmetry makes the SPH estimate exact for linear fields.
  struct Case {
    const char* name;
    Eigen::Matrix3d A;  ///< v = A x
  };
  Eigen::Matrix3d general, shear = Eigen::Matrix3d::Zero(), rotation = Eigen::Matrix3d::Zero();
  general << 0.3, 0.1, 0.0, 0.0, -0.2, 0.0, 0.2, 0.0, 0.5;
  shear(0, 1) = 0.7;                       // v = (0.7 y, 0, 0): div 0, |curl| 0.7
  rotation(0, 1) = -0.4, rotation(1, 0) = 0.4;  // v = 0.4 z x r: div 0, |curl| 0.8
  for (const Case& c : {Case{"general", general}, Case{"shear", shear}, Case{"rotation", rotation}}) {
    const Eigen::Matrix3d A = c.A;
    const double div = A.trace();
    const Vec3 curl(A(2, 1) - A(1, 2), A(0, 2) - A(2, 0), A(1, 0) - A(0, 1));
    const DerivativeErrors e = derivative_errors(
        24, [&](const Vec3& x) { return Vec3(A * x); }, [&](const Vec3&) { return div; },
        [&](const Vec3&) { return curl.norm(); });
    EXPECT_GT(e.checked, 100) << c.name;
    const double scale = std::max(std::fabs(div), curl.norm());
    EXPECT_LT(e.div, 1e-9 * scale) << c.name;
    EXPECT_LT(e.curl, 1e-9 * scale) << c.name;
  }
}

TEST(Sph, VelocityDerivativesConvergeAtSecondOrder) {
  // Smooth non-linear flows, one compressive (div = cos 2 pi x + cos 2 pi y, no curl) and
  // one rotational (no divergence, curl_z = cos 2 pi x + cos 2 pi y), on lattices of 16^3 and
  // 32^3: the error falls as h^2 (the kernel's smoothing), order 2 within 0.3. Measured RMS
  // errors 0.0387 and 0.0083 (order 2.2) for both, of a field of amplitude 2.
  const double k = 2 * M_PI;
  auto wave = [&](const Vec3& x) { return std::cos(k * x[0]) + std::cos(k * x[1]); };
  auto zero = [](const Vec3&) { return 0.0; };
  auto compressive = [&](int n) {
    return derivative_errors(n, [&](const Vec3& x) -> Vec3 { return Vec3(std::sin(k * x[0]), std::sin(k * x[1]), 0) / k; },
                             wave, zero).div;
  };
  auto rotational = [&](int n) {
    return derivative_errors(n, [&](const Vec3& x) -> Vec3 { return Vec3(-std::sin(k * x[1]), std::sin(k * x[0]), 0) / k; },
                             zero, [&](const Vec3& x) { return std::fabs(wave(x)); }).curl;
  };
  const double c16 = compressive(16), c32 = compressive(32), r16 = rotational(16), r32 = rotational(32);
  RecordProperty("div_errors", std::to_string(c16) + " " + std::to_string(c32));
  RecordProperty("curl_errors", std::to_string(r16) + " " + std::to_string(r32));
  EXPECT_NEAR(std::log2(c16 / c32), 2.0, 0.3) << c16 << " " << c32;
  EXPECT_NEAR(std::log2(r16 / r32), 2.0, 0.3) << r16 << " " << r32;
  EXPECT_LT(c32, 0.015);
  EXPECT_LT(r32, 0.015);
}

TEST(Sph, GroupedNeighbourWalksAgreeWithBruteForce) {
  // Clustered gas (three Gaussian clumps of different widths and a uniform background), so
  // that groups, candidate lists and the walk of their own for a growing h are all used.
  // The density pass's rho_i with its final h_i, and the force pass's pair lists (every j
  // with r_ij < max(2 h_i, 2 h_j)), against sums over all particles.
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 11);
  std::vector<Vec3> pos;
  const double widths[] = {0.02, 0.06, 0.15};
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < 700; ++i)
      pos.emplace_back(0.3 + 0.2 * c + gsl_ran_gaussian(rng, widths[c]), 0.5 + gsl_ran_gaussian(rng, widths[c]),
                       0.5 + gsl_ran_gaussian(rng, widths[c]));
  for (int i = 0; i < 900; ++i) pos.emplace_back(gsl_rng_uniform(rng), gsl_rng_uniform(rng), gsl_rng_uniform(rng));
  gsl_rng_free(rng);
  GasSetup g(pos, 1.0 / double(pos.size()));
  g.density();
  for (auto& a : g.p.acc) a = Vec3::Zero();
  const std::vector<std::vector<uint32_t>> pairs = pair_lists_checked(g);
  const size_t n = g.p.size();
  double worst_rho = 0;
  size_t missing = 0, extra = 0;
  for (size_t i = 0; i < n; ++i) {
    const double hi = g.p.smoothing_length[i];
    double rho = 0;
    std::vector<uint32_t> expected;
    for (size_t j = 0; j < n; ++j) {
      const double r = (g.p.pos[i] - g.p.pos[j]).norm();
      rho += g.p.mass[j] * kernel_w<CubicSplineKernel>(r, hi);
      if (j != i && r < 2 * std::max(hi, g.p.smoothing_length[j])) expected.push_back(uint32_t(j));
    }
    worst_rho = std::max(worst_rho, std::fabs(g.p.density[i] / rho - 1));
    std::vector<uint32_t> got = pairs[i];
    std::sort(got.begin(), got.end());
    std::vector<uint32_t> diff;
    std::set_difference(expected.begin(), expected.end(), got.begin(), got.end(), std::back_inserter(diff));
    missing += diff.size();
    diff.clear();
    std::set_difference(got.begin(), got.end(), expected.begin(), expected.end(), std::back_inserter(diff));
    extra += diff.size();
  }
  EXPECT_LT(worst_rho, 1e-12);
  EXPECT_EQ(missing, 0u);
  EXPECT_EQ(extra, 0u);
}

namespace {

/// rho_i of every particle and the pairs r_ij < max(2h_i, 2h_j) by direct sums over the
/// periodic images within `images` boxes, against the density and force passes.
struct PeriodicCheck {
  double worst_rho = 0;
  size_t missing = 0, extra = 0;
};

PeriodicCheck check_periodic_against_images(GasSetup& g, int images) {
  for (auto& a : g.p.acc) a = Vec3::Zero();
  const std::vector<std::vector<uint32_t>> pairs = pair_lists_checked(g);
  PeriodicCheck c;
  const size_t n = g.p.size();
  for (size_t i = 0; i < n; ++i) {
    const double hi = g.p.smoothing_length[i];
    double rho = 0;
    std::vector<uint32_t> expected;
    for (size_t j = 0; j < n; ++j)
      for (int sx = -images; sx <= images; ++sx)
        for (int sy = -images; sy <= images; ++sy)
          for (int sz = -images; sz <= images; ++sz) {
            const double r = (g.p.pos[i] - g.p.pos[j] - g.box * Vec3(sx, sy, sz)).norm();
            rho += g.p.mass[j] * kernel_w<CubicSplineKernel>(r, hi);
            if (j != i && r < 2 * std::max(hi, g.p.smoothing_length[j])) expected.push_back(uint32_t(j));
          }
    c.worst_rho = std::max(c.worst_rho, std::fabs(g.p.density[i] / rho - 1));
    std::vector<uint32_t> got = pairs[i];
    std::sort(got.begin(), got.end());
    std::sort(expected.begin(), expected.end());
    std::vector<uint32_t> diff;
    std::set_difference(expected.begin(), expected.end(), got.begin(), got.end(), std::back_inserter(diff));
    c.missing += diff.size();
    diff.clear();
    std::set_difference(got.begin(), got.end(), expected.begin(), expected.end(), std::back_inserter(diff));
    c.extra += diff.size();
  }
  return c;
}

std::vector<Vec3> random_in_box(size_t n, double box, unsigned long seed) {
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, seed);
  std::vector<Vec3> pos(n);
  // Half the gas in a clump that straddles a corner of the box, so that groups, walks and
  // pairs cross the faces.
  for (size_t i = 0; i < n; ++i) {
    Vec3 x(gsl_rng_uniform(rng), gsl_rng_uniform(rng), gsl_rng_uniform(rng));
    if (i % 2) x = Vec3(gsl_ran_gaussian(rng, 0.05), gsl_ran_gaussian(rng, 0.05), gsl_ran_gaussian(rng, 0.05));
    for (int d = 0; d < 3; ++d) x[d] = into_box(x[d] * box, box);
    pos[i] = x;
  }
  gsl_rng_free(rng);
  return pos;
}

}  // namespace

TEST(Sph, PeriodicLatticeIsUniformThroughTheFaces) {
  // A 12^3 lattice filling a periodic box of side 1 (mass 1/12^3: rho = 1): every particle
  // is equivalent, at the faces as inside, so all densities, h and Omega are the same and
  // every force vanishes by symmetry.
  const int n = 12;
  std::vector<Vec3> pos = lattice(n, 1.0 / n);
  for (auto& x : pos) x += Vec3::Constant(0.5 / n);
  GasSetup g(pos, 1.0 / (n * n * n));
  g.box = 1;
  g.density();
  const auto [lo, hi] = std::minmax_element(g.p.density.begin(), g.p.density.end());
  EXPECT_LT(*hi / *lo - 1, 1e-9);
  EXPECT_REL_NEAR(g.p.density[0], 1.0, 0.01);
  g.forces();
  const double pressure = g.terms.p_over_rho2[0] * g.p.grad_h_omega[0] * g.now.rho[0] * g.now.rho[0];
  const double scale = pressure / g.p.density[0] / (2 * g.p.smoothing_length[0]);  // P / (rho 2h)
  double worst = 0;
  for (const auto& a : g.p.acc) worst = std::max(worst, a.norm() / scale);
  EXPECT_LT(worst, 1e-10);
}

TEST(Sph, PeriodicWalksAgreeWithImageSums) {
  // Clustered gas across a corner of the box: densities and pair lists against sums over
  // the 27 nearest boxes.
  GasSetup g(random_in_box(1500, 1.0, 5), 1.0 / 1500);
  g.box = 1;
  g.density();
  const PeriodicCheck c = check_periodic_against_images(g, 1);
  EXPECT_LT(c.worst_rho, 1e-12);
  EXPECT_EQ(c.missing, 0u);
  EXPECT_EQ(c.extra, 0u);
}

TEST(Sph, PeriodicKernelsWiderThanHalfTheBox) {
  // 4^3 particles with 64 neighbours: 2h is about 0.62 of the box, so a particle meets
  // several images of one neighbour (and of itself), which the walk must all hand over.
  GasSetup g(random_in_box(64, 1.0, 9), 1.0 / 64);
  g.box = 1;
  g.density();
  double worst = 0;
  for (size_t i = 0; i < g.p.size(); ++i) {
    double rho = 0;
    for (size_t j = 0; j < g.p.size(); ++j)
      for (int sx = -2; sx <= 2; ++sx)
        for (int sy = -2; sy <= 2; ++sy)
          for (int sz = -2; sz <= 2; ++sz)
            rho += g.p.mass[j] *
                   kernel_w<CubicSplineKernel>((g.p.pos[i] - g.p.pos[j] - Vec3(sx, sy, sz)).norm(),
                                               g.p.smoothing_length[i]);
    worst = std::max(worst, std::fabs(g.p.density[i] / rho - 1));
  }
  EXPECT_GT(2 * *std::max_element(g.p.smoothing_length.begin(), g.p.smoothing_length.end()), 0.5);
  EXPECT_LT(worst, 1e-12);
}

TEST(Sph, PeriodicForcesConserveAndDoNotDependOnWhereTheBoxIsCut) {
  // Random velocities and energies in a clustered periodic box: one force evaluation
  // conserves momentum and energy to rounding, and moving every particle by a fixed offset
  // (wrapped, so the box faces cut the gas elsewhere) changes rho, the accelerations and
  // du/dt by rounding only (with h solved to rounding).
  const std::vector<Vec3> pos = random_in_box(2000, 2.0, 21);
  auto run = [&](const Vec3& offset) {
    std::vector<Vec3> moved(pos);
    for (auto& x : moved)
      for (int d = 0; d < 3; ++d) x[d] = into_box(x[d] + offset[d], 2.0);
    GasSetup g(moved, 1.0 / 2000);
    g.box = 2;
    g.prm.neighbour_tolerance = 1e-12;  // h to rounding: the iteration starts from a different guess
    gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 4);
    for (size_t i = 0; i < g.p.size(); ++i) {
      g.p.vel[i] = Vec3(gsl_ran_gaussian(rng, 1), gsl_ran_gaussian(rng, 1), gsl_ran_gaussian(rng, 1));
      g.p.internal_energy[i] = 0.5 + gsl_rng_uniform(rng);
    }
    gsl_rng_free(rng);
    g.density();
    g.forces();
    return g;
  };
  GasSetup a = run(Vec3::Zero()), b = run(Vec3(0.61, 1.37, 0.05));
  Vec3 momentum = Vec3::Zero();
  double power = 0, scale_p = 0, scale_e = 0, d_rho = 0, d_acc = 0, d_dudt = 0, acc_scale = 0, dudt_scale = 0;
  for (size_t i = 0; i < a.p.size(); ++i) {
    const double m = a.p.mass[i];
    momentum += m * a.p.acc[i];
    scale_p += m * a.p.acc[i].norm();
    power += m * (a.p.vel[i].dot(a.p.acc[i]) + a.p.internal_energy_rate[i]);
    scale_e += m * (std::fabs(a.p.vel[i].dot(a.p.acc[i])) + std::fabs(a.p.internal_energy_rate[i]));
    d_rho = std::max(d_rho, std::fabs(b.p.density[i] / a.p.density[i] - 1));
    d_acc = std::max(d_acc, (b.p.acc[i] - a.p.acc[i]).norm());
    d_dudt = std::max(d_dudt, std::fabs(b.p.internal_energy_rate[i] - a.p.internal_energy_rate[i]));
    acc_scale = std::max(acc_scale, a.p.acc[i].norm());
    dudt_scale = std::max(dudt_scale, std::fabs(a.p.internal_energy_rate[i]));
  }
  EXPECT_LT(momentum.norm() / scale_p, 1e-14);
  EXPECT_LT(std::fabs(power) / scale_e, 1e-14);
  EXPECT_LT(d_rho, 1e-10);
  EXPECT_LT(d_acc / acc_scale, 1e-9);
  EXPECT_LT(d_dudt / dudt_scale, 1e-9);
}
