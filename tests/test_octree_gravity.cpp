// Octree structure, spline softening and tree forces against direct summation.
#include <gsl/gsl_rng.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "gravity.hpp"
#include "gravity_direct.hpp"
#include "king.hpp"
#include "softening.hpp"
#include "test_util.hpp"

using namespace protogal;

namespace {

struct Errors {
  double median, p99, max;
};

Errors relative_errors(const std::vector<Vec3>& a, const std::vector<Vec3>& ref) {
  std::vector<double> e(a.size());
  for (size_t i = 0; i < a.size(); ++i) e[i] = (a[i] - ref[i]).norm() / ref[i].norm();
  std::sort(e.begin(), e.end());
  return {e[e.size() / 2], e[size_t(0.99 * double(e.size()))], e.back()};
}

GravityParams params(double theta, double eps) {
  GravityParams g;
  g.G = 1;
  g.theta = theta;
  g.softening.fill(eps);
  return g;
}

std::vector<uint32_t> all_of(const ParticleStore& p) {
  std::vector<uint32_t> v(p.size());
  std::iota(v.begin(), v.end(), 0u);
  return v;
}

/// Direct-summation accelerations and potentials for every particle, Plummer-equivalent softening eps.
std::pair<std::vector<Vec3>, std::vector<double>> direct_reference(const ParticleStore& p, double eps) {
  std::vector<Vec3> acc;
  std::vector<double> pot;
  gravity_direct(p.pos, p.mass, std::vector<double>(p.size(), kSplineSupportPerPlummer * eps), 1.0, all_of(p), acc,
                 pot);
  return {acc, pot};
}

}  // namespace

TEST(Softening, SplineIsPlummerEquivalentAndContinuous) {
  const double eps = 0.1, h = kSplineSupportPerPlummer * eps;
  double f;
  EXPECT_REL_NEAR(spline_potential_force(0.0, h, f), -1.0 / eps, 1e-12);
  for (double u : {0.5, 1.0}) {
    double fl, fr;
    const double pl = spline_potential_force(std::pow(u * h * (1 - 1e-9), 2), h, fl);
    const double pr = spline_potential_force(std::pow(u * h * (1 + 1e-9), 2), h, fr);
    EXPECT_REL_NEAR(pl, pr, 1e-7) << "potential at u = " << u;
    EXPECT_REL_NEAR(fl, fr, 1e-7) << "force at u = " << u;
  }
  // Exactly Newtonian beyond the support; force = -dphi/dr inside it.
  EXPECT_DOUBLE_EQ(spline_potential_force(4 * h * h, h, f), -1.0 / (2 * h));
  EXPECT_DOUBLE_EQ(f, 1.0 / (8 * h * h * h));
  for (double r = 0.05 * h; r < h; r += 0.1 * h) {
    const double dr = 1e-6 * h;
    double f0, tmp;
    spline_potential_force(r * r, h, f0);
    const double dphi = (spline_potential_force((r + dr) * (r + dr), h, tmp) -
                         spline_potential_force((r - dr) * (r - dr), h, tmp)) / (2 * dr);
    EXPECT_REL_NEAR(f0 * r, dphi, 1e-6) << "r/h = " << r / h;
  }
}

TEST(Softening, MultipoleTermsAreTheSplinesDerivatives) {
  // q1 = P'/u, q2 = q1'/u, q3u2 = u q2' (h = 1) against centred differences, inside the core,
  // the outer shell and beyond (where they are Newtonian: P = -1/u, q1 = 1/u^3).
  const double du = 1e-5;
  for (double u = 0.03; u < 1.6; u += 0.0371) {
    if (std::fabs(u - 0.5) < 0.01 || std::fabs(u - 1) < 0.01) continue;
    const auto t = spline_multipole_terms(u);
    const auto lo = spline_multipole_terms(u - du), hi = spline_multipole_terms(u + du);
    EXPECT_NEAR(t.q1, (hi.P - lo.P) / (2 * du) / u, 1e-6 * std::max(1.0, std::fabs(t.q1))) << "u = " << u;
    EXPECT_NEAR(t.q2, (hi.q1 - lo.q1) / (2 * du) / u, 1e-6 * std::max(1.0, std::fabs(t.q2))) << "u = " << u;
    EXPECT_NEAR(t.q3u2, u * (hi.q2 - lo.q2) / (2 * du), 1e-5 * std::max(1.0, std::fabs(t.q3u2))) << "u = " << u;
    if (u > 1) {
      EXPECT_REL_NEAR(t.P, -1 / u, 1e-14);
      EXPECT_REL_NEAR(t.q1, 1 / (u * u * u), 1e-14);
    }
  }
}

TEST(Octree, OutwardRoundingIsNextafter) {
  // The boxes' inline rounding gives std::nextafter's values, so that the walks' bits are
  // those of any other way of rounding a box outward.
  const double big = double(std::numeric_limits<float>::max());
  for (double v : {0.0, -0.0, 1.0, -1.0, 0.1, -0.1, 1e-45, -1e-45, 1e-40, 3.0e38, -3.0e38, big, -big, 2 * big,
                   -2 * big, 12345.678901234, -6.02e23, 1.0 + 1e-12}) {
    EXPECT_EQ(float_below(v), std::nextafter(float(v), -HUGE_VALF)) << v;
    EXPECT_EQ(float_above(v), std::nextafter(float(v), HUGE_VALF)) << v;
    EXPECT_LT(float_below(v), v);
    EXPECT_GT(float_above(v), v);
  }
}

TEST(Octree, NodesPartitionParticlesAndCarryTheirMass) {
  // One softening support, and two (alternating particles): with two, each class has its
  // own subtree below the root, so every other node holds a single support.
  const ParticleStore p = king_particles(5000);
  for (const bool two_classes : {false, true}) {
    std::vector<double> support(p.size(), 0.01);
    if (two_classes)
      for (size_t i = 0; i < p.size(); i += 2) support[i] = 0.03;
    Octree tree;
    tree.build(p.pos, p.mass, support, 8);
    std::vector<int> seen(p.size(), 0);
    size_t mixed = 0;
    for (const auto& nd : tree.nodes()) {
      const WalkNode& w = nd.walk;
      double m = 0, second = 0;
      for (uint32_t k = nd.begin; k < nd.end(); ++k) {
        m += tree.mass(k);
        const double* q = tree.position(k);
        for (int d = 0; d < 3; ++d) {
          EXPECT_TRUE(q[d] >= w.lo[d] && q[d] <= w.hi[d]);
          second += tree.mass(k) * (q[d] - nd.com[d]) * (q[d] - nd.com[d]);
        }
      }
      // The box and the moments are stored in single precision: the box is the exact one
      // rounded outward by one unit of the last place (at most 2^-22 of a coordinate wider
      // on each side), the cube's squared side and the moments the double values rounded
      // (2^-24 of the value, or below FLT_MIN the spacing of single precision's denormals,
      // plus the double sums' own 1e-10).
      for (int d = 0; d < 3; ++d) {
        const double slack = 0x1p-22 * std::max(std::fabs(double(w.lo[d])), std::fabs(double(w.hi[d])));
        EXPECT_LE(double(w.hi[d]) - w.lo[d], std::sqrt(double(w.side2)) * (1 + 0x1p-24) + 2 * slack) << "within its cube";
      }
      constexpr double denormal = std::numeric_limits<float>::denorm_min();
      EXPECT_NEAR(w.mass, m, (0x1p-24 + 1e-12) * m + denormal);
      EXPECT_NEAR(nd.second_moment, second, (0x1p-24 + 1e-10) * second + denormal);
      if (w.min_softening != w.max_softening) ++mixed;
      if (w.leaf)
        for (uint32_t k = nd.begin; k < nd.end(); ++k) seen[tree.order()[k]]++;
    }
    EXPECT_EQ(mixed, two_classes ? 1u : 0u) << "only the root holds both supports";
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
    size_t covered = 0;
    for (uint32_t g : tree.groups(32)) covered += tree.nodes()[g].walk.count;
    EXPECT_EQ(covered, p.size());
  }
}

TEST(Octree, RebuildFromThePreviousOrderGivesTheFreshTree) {
  // A rebuild sorts the keys starting from the previous tree's order (almost sorted after
  // small moves; after a large reshuffle the bounded insertion sort gives up and a full
  // sort runs). Either way the tree must be the one a fresh build gives.
  ParticleStore p = king_particles(4000);
  std::vector<double> support(p.size(), 0.01);
  for (size_t i = 0; i < p.size(); i += 3) support[i] = 0.03;
  Octree reused;
  reused.build(p.pos, p.mass, support, 8);
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  for (const double step : {1e-4, 1e-2, 1.0}) {  // fractions of the system's size
    for (auto& x : p.pos)
      for (int d = 0; d < 3; ++d) x[d] += step * (gsl_rng_uniform(rng) - 0.5);
    reused.build(p.pos, p.mass, support, 8);
    Octree fresh;
    fresh.build(p.pos, p.mass, support, 8);
    EXPECT_EQ(reused.order(), fresh.order()) << "move " << step;
    ASSERT_EQ(reused.nodes().size(), fresh.nodes().size()) << "move " << step;
    for (size_t n = 0; n < fresh.nodes().size(); ++n) {
      EXPECT_EQ(reused.nodes()[n].begin, fresh.nodes()[n].begin);
      EXPECT_EQ(reused.nodes()[n].end(), fresh.nodes()[n].end());
      EXPECT_EQ(reused.nodes()[n].walk.mass, fresh.nodes()[n].walk.mass);
    }
  }
  gsl_rng_free(rng);
}

TEST(Octree, RenumberedRebuildGivesTheFreshTree) {
  // Particles leave and arrive between two builds, in two rounds as on several processes;
  // the build that starts from the renumbered order must give the tree of a fresh build.
  ParticleStore p = king_particles(6000);
  std::vector<double> support(p.size(), 0.01);
  Octree reused;
  reused.build(p.pos, p.mass, support, 8);
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  for (const size_t arrivals : {0, 1, 7, 300}) {
    for (int round = 0; round < 2; ++round) {
      // Every 50th particle leaves; `arrivals` new ones are put in at random places.
      std::vector<Vec3> pos;
      std::vector<double> mass;
      const size_t n_old = p.pos.size();
      std::vector<uint32_t> new_index(n_old, UINT32_MAX);
      size_t left = arrivals;
      for (size_t i = 0; i < n_old; ++i) {
        if (left > 0 && gsl_rng_uniform(rng) < double(arrivals) / double(n_old)) {
          pos.push_back(Vec3(gsl_rng_uniform(rng) - 0.5, gsl_rng_uniform(rng) - 0.5, gsl_rng_uniform(rng) - 0.5));
          mass.push_back(p.mass[i]);
          --left;
        }
        if (i % 50 == 7) continue;
        new_index[i] = static_cast<uint32_t>(pos.size());
        pos.push_back(p.pos[i]);
        mass.push_back(p.mass[i]);
      }
      for (; left > 0; --left) {
        pos.push_back(Vec3(gsl_rng_uniform(rng), 0.2, -0.3));
        mass.push_back(p.mass[0]);
      }
      reused.renumber(new_index, pos.size());
      ASSERT_EQ(reused.order().size(), pos.size()) << "renumbered, not left to a fresh sort";
      p.pos = pos;
      p.mass = mass;
    }
    for (auto& x : p.pos) x[0] += 1e-4 * (gsl_rng_uniform(rng) - 0.5);  // and a step's drift
    support.assign(p.pos.size(), 0.01);
    reused.build(p.pos, p.mass, support, 8);
    Octree fresh;
    fresh.build(p.pos, p.mass, support, 8);
    EXPECT_EQ(reused.order(), fresh.order()) << arrivals << " arrivals";
    ASSERT_EQ(reused.nodes().size(), fresh.nodes().size()) << arrivals << " arrivals";
    size_t differing = 0;
    for (size_t n = 0; n < fresh.nodes().size(); ++n)
      differing += reused.nodes()[n].begin != fresh.nodes()[n].begin ||
                   reused.nodes()[n].walk.count != fresh.nodes()[n].walk.count ||
                   reused.nodes()[n].walk.mass != fresh.nodes()[n].walk.mass;
    EXPECT_EQ(differing, 0u) << arrivals << " arrivals";
  }
  gsl_rng_free(rng);
}

TEST(Octree, BuildIsTheSameForAnyNumberOfThreads) {
  // The threads build pieces of the tree whose places are fixed before any is built, and
  // sum the top nodes' moments after the pieces': every node must come out bit for bit as
  // one thread makes it, the root over two softening classes included.
  ParticleStore p = king_particles(30000);
  std::vector<double> support(p.size(), 0.01), sph(p.size());
  for (size_t i = 0; i < p.size(); i += 3) support[i] = 0.03;
  for (size_t i = 0; i < p.size(); ++i) sph[i] = 0.02 + 1e-3 * double(i % 7);
  auto built_with = [&](int threads) {
#ifdef _OPENMP
    const int before = omp_get_max_threads();
    omp_set_num_threads(threads);
#endif
    Octree t;
    t.build(p.pos, p.mass, support, 8);
    t.set_sph_support(sph, p.size() / 2);
#ifdef _OPENMP
    omp_set_num_threads(before);
#endif
    return t;
  };
  const Octree one = built_with(1);
  ASSERT_GT(one.nodes().size(), 1000u);
  for (const int threads : {2, 3, 7}) {
    const Octree many = built_with(threads);
    EXPECT_EQ(many.order(), one.order());
    size_t softening_differing = 0;
    for (uint32_t k = 0; k < one.size(); ++k) softening_differing += many.softening(k) != one.softening(k);
    EXPECT_EQ(softening_differing, 0u);
    size_t sph_differing = 0;
    for (uint32_t k = 0; k < one.size(); ++k) sph_differing += many.is_sph(k) != one.is_sph(k);
    EXPECT_EQ(sph_differing, 0u);
    ASSERT_EQ(many.nodes().size(), one.nodes().size()) << threads << " threads";
    size_t differing = 0;
    for (size_t n = 0; n < one.nodes().size(); ++n) {
      const OctreeNode& a = many.nodes()[n];
      const OctreeNode& b = one.nodes()[n];
      const WalkNode& wa = a.walk;
      const WalkNode& wb = b.walk;
      const bool same =
          std::memcmp(wa.com, wb.com, sizeof wa.com) == 0 && wa.side2 == wb.side2 &&
          std::memcmp(wa.lo, wb.lo, sizeof wa.lo) == 0 && std::memcmp(wa.hi, wb.hi, sizeof wa.hi) == 0 &&
          wa.mass == wb.mass && wa.max_softening == wb.max_softening && wa.min_softening == wb.min_softening &&
          wa.skip == wb.skip && wa.count == wb.count && wa.leaf == wb.leaf && wa.has_sph == wb.has_sph &&
          std::memcmp(a.com, b.com, sizeof a.com) == 0 && a.max_sph_support == b.max_sph_support &&
          std::memcmp(a.quad, b.quad, sizeof a.quad) == 0 && a.second_moment == b.second_moment && a.begin == b.begin;
      differing += !same;
    }
    EXPECT_EQ(differing, 0u) << threads << " threads";
  }
}

TEST(Gravity, DirectSummationConservesMomentum) {
  ParticleStore p = king_particles(2000);
  std::vector<Vec3> acc;
  std::vector<double> pot;
  gravity_direct(p.pos, p.mass, std::vector<double>(p.size(), 0.028), 1.0, all_of(p), acc, pot);
  Vec3 f = Vec3::Zero();
  double scale = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    f += p.mass[i] * acc[i];
    scale += p.mass[i] * acc[i].norm();
  }
  EXPECT_LT(f.norm() / scale, 1e-14);
}

TEST(Gravity, TreeMatchesDirectSummation) {
  // N = 20000 King W0 = 5, Plummer-equivalent softening 0.01. Measured (median, p99):
  // theta 0.5: 1.1e-4, 6.9e-4; 0.7: 5.3e-4, 3.2e-3; 1.0: 1.5e-3, 1.0e-2 (the bounds were set at
  // about 1.5x an earlier, less accurate tree's figures), so a regression in the
  // multipoles or the opening test shows; the issue expects a median well below 1e-3 at theta = 0.5.
  ParticleStore p = king_particles(20000);
  const auto [acc_ref, pot_ref] = direct_reference(p, 0.01);

  struct Case {
    double theta, median_max, p99_max;
  };
  for (const Case& c : {Case{0.5, 3e-4, 1.2e-3}, Case{0.7, 1.1e-3, 5.5e-3}, Case{1.0, 4.3e-3, 2e-2}}) {
    Gravity g(params(c.theta, 0.01));
    Octree tree;
    g.build_tree(tree, p, g.params().static_frame());
    g.compute(p, tree, all_of(p), false);
    const Errors e = relative_errors(p.acc, acc_ref);
    RecordProperty("median_theta_" + std::to_string(c.theta), std::to_string(e.median));
    RecordProperty("p99_theta_" + std::to_string(c.theta), std::to_string(e.p99));
    EXPECT_LT(e.median, c.median_max) << "theta = " << c.theta << " (p99 " << e.p99 << ")";
    EXPECT_LT(e.p99, c.p99_max) << "theta = " << c.theta << " (median " << e.median << ")";
    double pot_err = 0;
    for (size_t i = 0; i < p.size(); ++i) pot_err = std::max(pot_err, std::fabs(p.pot[i] / pot_ref[i] - 1));
    EXPECT_LT(pot_err, c.p99_max) << "potential, theta = " << c.theta;
  }
}

TEST(Gravity, RelativeCriterionUsesOldAccelerations) {
  ParticleStore p = king_particles(20000);
  const auto [acc_ref, pot_ref] = direct_reference(p, 0.01);
  GravityParams gp = params(0.5, 0.01);
  gp.opening = OpeningCriterion::relative;
  gp.force_tolerance = 0.002;
  Gravity g(gp);
  Octree tree;
  g.build_tree(tree, p, g.params().static_frame());
  g.compute(p, tree, all_of(p), false);  // first call: no old accelerations, Barnes-Hut
  const GravityStats s = g.compute(p, tree, all_of(p), true);
  const Errors e = relative_errors(p.acc, acc_ref);
  EXPECT_GT(s.node_interactions, 0u);
  EXPECT_LT(e.p99, 1e-2) << "median " << e.median;
}

TEST(Gravity, ActiveSubsetGetsTheSameForces) {
  ParticleStore p = king_particles(3000);
  Gravity g(params(0.5, 0.01));
  Octree tree;
  g.build_tree(tree, p, g.params().static_frame());
  g.compute(p, tree, all_of(p), false);
  const std::vector<Vec3> full = p.acc;
  std::vector<uint32_t> some;
  for (uint32_t i = 0; i < p.size(); i += 7) some.push_back(i);
  for (auto& a : p.acc) a = Vec3::Zero();
  g.compute(p, tree, some, false);
  // A smaller group sees a stricter opening test, so forces agree to the tree accuracy.
  for (uint32_t i : some) EXPECT_LT((p.acc[i] - full[i]).norm() / full[i].norm(), 5e-3);
  EXPECT_EQ(p.acc[1], Vec3::Zero());
}

TEST(Gravity, ATreeBuiltOverOtherArraysIsRefused) {
  // The tree reads positions, masses and softening classes from the arrays it was built
  // over: a copy of the store (the same particles, other arrays), one with only the classes
  // elsewhere, or a store of another size is refused.
  ParticleStore p = king_particles(1000);
  Gravity g(params(0.5, 0.01));
  Octree tree;
  g.build_tree(tree, p, g.params().static_frame());
  ParticleStore copy = p;
  EXPECT_THROW(g.compute(copy, tree, all_of(copy), false), std::logic_error);
  p.remove_marked(std::vector<uint8_t>(p.size(), 0));  // the same arrays, unchanged
  EXPECT_NO_THROW(g.compute(p, tree, all_of(p), false));
  {  // only the softening classes, which it reads too, in other memory
    ParticleStore moved = p;
    std::swap(moved.pos, p.pos);  // the tree's positions and masses, beside copied classes
    std::swap(moved.mass, p.mass);
    EXPECT_THROW(g.compute(moved, tree, all_of(moved), false), std::logic_error);
    std::swap(moved.pos, p.pos);
    std::swap(moved.mass, p.mass);
  }
  std::vector<uint8_t> drop(p.size(), 0);
  drop[7] = 1;
  p.remove_marked(drop);
  EXPECT_THROW(g.compute(p, tree, all_of(p), false), std::logic_error);
}

TEST(Gravity, SoftenedNodesMatchDirectSummationWithLargeSoftening) {
  // The regime of a cosmological sphere at high redshift: softening supports of 0.14 and
  // 0.35 (two classes) in a sphere of radius 1, plus a core denser than the softening
  // resolves. Nodes inside a support act through softened multipoles instead of being
  // opened. Measured at theta = 0.7 (median, p99, largest potential error): 3.4e-4, 2.3e-3,
  // 1.7e-3 with 1270 interactions per particle (opening those nodes, as before, gave 3.5e-4,
  // 1.8e-3 with 1730). Bounds: 2x the median, 1.2x the 99th percentile, 1.6x the potential.
  const size_t n = 8000;
  ParticleStore p;
  p.resize(n, 0);
  gsl_rng* rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 11);
  for (size_t i = 0; i < n; ++i) {
    Vec3 x;
    do x = Vec3(2 * gsl_rng_uniform(rng) - 1, 2 * gsl_rng_uniform(rng) - 1, 2 * gsl_rng_uniform(rng) - 1);
    while (x.squaredNorm() > 1);
    if (i % 4 == 0) x *= 0.1;  // a quarter of the mass in the core, r < 0.1
    p.type[i] = type_dm;
    p.softening_class[i] = static_cast<uint8_t>(i % 2);
    p.id[i] = i + 1;
    p.mass[i] = 1.0 / double(n);
    p.pos[i] = x;
  }
  gsl_rng_free(rng);
  GravityParams gp = params(0.7, 0.05);
  gp.softening[1] = 0.125;
  Gravity g(gp);
  Octree tree;
  const std::vector<double> support = g.softening_support(p, g.params().static_frame());
  std::vector<Vec3> acc_ref;
  std::vector<double> pot_ref;
  gravity_direct(p.pos, p.mass, support, 1.0, all_of(p), acc_ref, pot_ref);
  g.build_tree(tree, p, g.params().static_frame());
  const GravityStats s = g.compute(p, tree, all_of(p), false);
  const Errors e = relative_errors(p.acc, acc_ref);
  RecordProperty("median", std::to_string(e.median));
  RecordProperty("p99", std::to_string(e.p99));
  RecordProperty("interactions_per_particle", std::to_string(double(s.node_interactions + s.particle_interactions) / n));
  EXPECT_LT(e.median, 7e-4) << "p99 " << e.p99;
  EXPECT_LT(e.p99, 2.8e-3) << "median " << e.median;
  double pot_err = 0;
  for (size_t i = 0; i < n; ++i) pot_err = std::max(pot_err, std::fabs(p.pot[i] / pot_ref[i] - 1));
  RecordProperty("potential_max_error", std::to_string(pot_err));
  EXPECT_LT(pot_err, 2.8e-3);
}
