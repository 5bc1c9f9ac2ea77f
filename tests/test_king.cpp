// King models (docs/physics.md#king-models): tidal radii against the derived table, the realised
// particle distribution against the analytic model, and the stretched grid's quiet start.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "gravity_direct.hpp"

#include "king.hpp"
#include "placement.hpp"
#include "test_util.hpp"

using namespace protogal;

namespace {

struct TidalRow {
  double W0, rt_over_r0, rt;
};

}  // namespace

TEST(King, TidalRadiiMatchTable) {
  // docs/physics.md#king-models ([derived], G = M = <v^2> = 1); the issue asks for 0.3%.
  for (const TidalRow& row : {TidalRow{3, 4.699, 1.566}, TidalRow{5, 10.697, 2.179}, TidalRow{7, 33.71, 3.488}}) {
    const KingModel m(row.W0);
    EXPECT_REL_NEAR(m.concentration_ratio(), row.rt_over_r0, 3e-3) << "W0 = " << row.W0;
    EXPECT_REL_NEAR(m.tidal_radius(), row.rt, 3e-3) << "W0 = " << row.W0;
    // The model's own 2K/|W| from quadrature: 1 for an exact solution (quadrature accuracy ~1e-6).
    EXPECT_REL_NEAR(m.virial_ratio(), 1.0, 1e-5) << "W0 = " << row.W0;
  }
}

TEST(King, W5ProfileMatchesTable) {
  // docs/physics.md#king-models: sigma, r0, r_half and M(<r) for W0 = 5 (quoted to 3-4 digits).
  const KingModel m(5);
  EXPECT_REL_NEAR(m.sigma(), 0.7616, 1e-3);
  EXPECT_REL_NEAR(m.king_radius(), 0.2037, 2e-3);
  EXPECT_REL_NEAR(m.radius_enclosing(0.5), 0.4069, 2e-3);
  const double r[] = {0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5};
  const double M[] = {0.034, 0.170, 0.339, 0.613, 0.814, 0.918, 0.9905};
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(m.mass_within(r[i]), M[i], 1.5e-3) << "r = " << r[i];
  EXPECT_REL_NEAR(m.density(0.1), 7.07, 5e-3);
  EXPECT_REL_NEAR(m.potential(0.0), -3.359, 2e-3);
}

TEST(King, MassProfileInverseIsConsistent) {
  const KingModel m(5);
  double worst = 0;
  for (int i = 1; i < 2000; ++i) {
    const double q = i / 2000.0;
    worst = std::max(worst, std::fabs(m.mass_within(m.radius_enclosing(q)) - q));
  }
  EXPECT_LT(worst, 1e-5);
}

TEST(King, StretchedGridIsQuieterThanRandom) {
  // The quiet start's point: M(<r) of the realisation follows the model far more closely.
  // Random placement has KS distance ~ 0.87/sqrt(N) (median of the Kolmogorov distribution);
  // the stretched grid is exact up to the half-particle offset, 0.5/N.
  const KingModel m(5);
  const size_t n = 20000;
  auto radius = [&](double q) { return m.radius_enclosing(q); };
  auto cdf = [&](double r) { return m.mass_within(r); };
  Rng rng(7);
  const double ks_grid = ks_distance(place_stretched_grid(n, radius), cdf);
  const double ks_random = ks_distance(place_random(n, radius, rng.get()), cdf);
  RecordProperty("ks_grid", std::to_string(ks_grid));
  RecordProperty("ks_random", std::to_string(ks_random));
  EXPECT_LT(ks_grid, 1.0 / n);
  EXPECT_GT(ks_random, 0.3 / std::sqrt(double(n)));  // the Kolmogorov distribution's 0.1% quantile is ~0.44/sqrt(N)
  EXPECT_LT(ks_grid * 20, ks_random);
}

TEST(King, RealisationFollowsModel) {
  // N = 20000 as the issue asks. Statistics: KS distance of M(<r); per-bin z-scores of the
  // mean v^2 in 10 equal-count radial bins against the model's <v^2>(r) averaged over the
  // same particles (sampling error std(v^2)/sqrt(n)); virial ratio with direct-summation
  // potentials (softening 1e-3, far below the interparticle spacing).
  const size_t n = 20000;
  const KingModel m(5);
  for (const char* placement : {"grid", "random"}) {
    Parameters prm;
    king_declare_params(prm);
    prm.set("King", "N", std::to_string(n));
    prm.set("King", "placement", placement);
    prm.resolve();
    const Snapshot s = king_make(prm);
    const ParticleStore& p = s.particles;
    const double ks = ks_distance(p.pos, [&](double r) { return m.mass_within(r); });
    if (std::string(placement) == "grid") EXPECT_LT(ks, 1.0 / double(n)) << placement;
    else EXPECT_LT(ks, 1.63 / std::sqrt(double(n))) << placement;  // 99% point of the Kolmogorov distribution

    std::vector<size_t> idx(n);
    std::iota(idx.begin(), idx.end(), size_t(0));
    std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return p.pos[a].norm() < p.pos[b].norm(); });
    const size_t bins = 10, per = n / bins;
    for (size_t b = 0; b < bins; ++b) {
      double sum = 0, sum2 = 0, model = 0;
      for (size_t k = b * per; k < (b + 1) * per; ++k) {
        const double v2 = p.vel[idx[k]].squaredNorm();
        sum += v2;
        sum2 += v2 * v2;
        model += m.mean_v2(p.pos[idx[k]].norm());
      }
      const double mean = sum / per, sd = std::sqrt(sum2 / per - mean * mean);
      const double z = (mean - model / per) / (sd / std::sqrt(double(per)));
      EXPECT_LT(std::fabs(z), 4.0) << placement << " bin " << b << ": <v^2> = " << mean << ", model " << model / per;
    }

    std::vector<uint32_t> all(n);
    std::iota(all.begin(), all.end(), 0u);
    std::vector<Vec3> acc;
    std::vector<double> pot;
    gravity_direct(p.pos, p.mass, std::vector<double>(n, 2.8e-3), 1.0, all, acc, pot);
    double K = 0, W = 0;
    for (size_t i = 0; i < n; ++i) {
      K += 0.5 * p.mass[i] * p.vel[i].squaredNorm();
      W += 0.5 * p.mass[i] * pot[i];
    }
    EXPECT_REL_NEAR(2 * K / std::fabs(W), 1.0, 0.02) << placement;
    EXPECT_REL_NEAR(K + W, -0.5, 0.02) << placement;
  }
}
