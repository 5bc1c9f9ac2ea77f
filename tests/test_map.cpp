// Projected maps: the line-of-sight kernel is normalised, a particle deposits exactly its
// mass, and a Plummer sphere's map holds the mass inside the frame.
#include <gsl/gsl_rng.h>
#include <gtest/gtest.h>

#include <cmath>

#include "kernel.hpp"
#include "map.hpp"
#include "placement.hpp"
#include "test_util.hpp"

using namespace protogal;

TEST(Map, ProjectedKernelIsNormalisedAndMatchesTheLineIntegral) {
  // int_0^2 F(q) 2 pi q dq = 1.
  double s = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double q = 2.0 * (k + 0.5) / n;
    s += projected_kernel(q) * 2 * M_PI * q * (2.0 / n);
  }
  EXPECT_REL_NEAR(s, 1.0, 1e-5);
  // At the centre: 2 int_0^2 w(s) ds = 2/pi (int_0^1 (1 - 1.5 s^2 + 0.75 s^3) + int_1^2 (2-s)^3/4) = 2/pi (0.6875 + 0.0625).
  EXPECT_REL_NEAR(projected_kernel(0.0), 2 / M_PI * 0.75, 1e-8);
  EXPECT_EQ(projected_kernel(2.0), 0.0);
}

TEST(Map, PlummerSphereMassInsideTheFrame) {
  Rng rng(2);
  ParticleStore p;
  const size_t n = 20000;
  p.resize(n, n);
  for (size_t i = 0; i < n; ++i) {
    const double q = gsl_rng_uniform_pos(rng.get());
    p.pos[i] = random_direction(rng.get()) / std::sqrt(std::pow(q, -2.0 / 3.0) - 1);
    p.mass[i] = 1.0 / n;
    p.type[i] = type_gas;
  }
  const std::vector<uint32_t> all = [&] {
    std::vector<uint32_t> v(n);
    for (size_t i = 0; i < n; ++i) v[i] = uint32_t(i);
    return v;
  }();
  const std::vector<double> h = adaptive_smoothing(p, all, 32);
  MapFrame fr;
  fr.side = fr.depth = 6;
  fr.pixels = 128;
  for (const MapView& v : map_views()) {
    const auto img = surface_density(p, all, h, fr, v);
    double mass = 0, inside = 0;
    for (double x : img) mass += x * (fr.side / fr.pixels) * (fr.side / fr.pixels);
    for (size_t i = 0; i < n; ++i)
      if (std::fabs(p.pos[i][0]) < 3 && std::fabs(p.pos[i][1]) < 3 && std::fabs(p.pos[i][2]) < 3) inside += p.mass[i];
    EXPECT_REL_NEAR(mass, inside, 0.01) << v.name;  // the kernels reaching over the frame's edge
    // The projected Plummer profile Sigma(R) = (1/pi) (1 + R^2)^-2 (a = M = 1), summed over
    // the pixels within R = 0.2 a (~770 particles there: 4% noise): within 10%.
    double map_core = 0, model_core = 0;
    const double pix = fr.side / fr.pixels;
    for (int j = 0; j < fr.pixels; ++j)
      for (int i = 0; i < fr.pixels; ++i) {
        const double x = -3 + (i + 0.5) * pix, y = -3 + (j + 0.5) * pix, R2 = x * x + y * y;
        if (R2 > 0.04) continue;
        map_core += img[size_t(j) * fr.pixels + i] * pix * pix;
        model_core += pix * pix / (M_PI * (1 + R2) * (1 + R2));
      }
    EXPECT_REL_NEAR(map_core, model_core, 0.1) << v.name;
  }
  // One particle in the middle of the frame deposits exactly its mass.
  ParticleStore one;
  one.resize(1, 1);
  one.mass[0] = 2.5;
  const auto img = surface_density(one, {0}, {0.7}, fr, map_views()[0]);
  double m = 0;
  for (double x : img) m += x * (fr.side / fr.pixels) * (fr.side / fr.pixels);
  EXPECT_REL_NEAR(m, 2.5, 1e-12);
}
