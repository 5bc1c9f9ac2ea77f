#include "placement.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace protogal {

Rng::Rng(unsigned long seed) : rng(gsl_rng_alloc(gsl_rng_mt19937)) { gsl_rng_set(rng, seed); }
Rng::~Rng() { gsl_rng_free(rng); }

Vec3 random_direction(gsl_rng* rng) {
  const double mu = 2 * gsl_rng_uniform(rng) - 1;
  const double phi = 2 * M_PI * gsl_rng_uniform(rng);
  const double s = std::sqrt(std::max(0.0, 1 - mu * mu));
  return Vec3(s * std::cos(phi), s * std::sin(phi), mu);
}

std::vector<Vec3> place_stretched_grid(size_t n, const RadiusOfMassFraction& radius) {
  if (n == 0) return {};
  // Lattice spacing for about 1.1 n points inside the unit sphere, shrunk until enough.
  double d = std::cbrt(4.0 * M_PI / (3.0 * 1.1 * double(n)));
  // Points carry their lattice indices so that ties (points on one lattice shell) can be
  // ordered in mirror pairs p, -p: a partly filled outer shell then adds no dipole, and the
  // centre of mass stays within one particle's offset of the origin.
  struct Point {
    Vec3 p;
    std::array<int, 3> ijk;
  };
  std::vector<Point> pts;
  while (true) {
    pts.clear();
    const int m = static_cast<int>(std::ceil(1.0 / d)) + 1;
    // Cell centres (offset by half a cell) so that no point sits at the origin.
    for (int i = -m; i < m; ++i)
      for (int j = -m; j < m; ++j)
        for (int k = -m; k < m; ++k) {
          const Vec3 p((i + 0.5) * d, (j + 0.5) * d, (k + 0.5) * d);
          if (p.squaredNorm() < 1.0) pts.push_back({p, {i, j, k}});
        }
    if (pts.size() >= n) break;
    d *= 0.98;
  }
  auto shell = [](const Point& a) {  // exact integer radius^2 of a cell centre, in (d/2)^2
    long s = 0;
    for (int v : a.ijk) s += long(2 * v + 1) * long(2 * v + 1);
    return s;
  };
  auto pair_key = [](const Point& a) {  // the same for p and its mirror -p
    const std::array<int, 3> mirror = {-a.ijk[0] - 1, -a.ijk[1] - 1, -a.ijk[2] - 1};
    return std::min(a.ijk, mirror);
  };
  std::vector<size_t> idx(pts.size());
  std::iota(idx.begin(), idx.end(), size_t(0));
  std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) {
    const long sa = shell(pts[a]), sb = shell(pts[b]);
    if (sa != sb) return sa < sb;
    const auto ka = pair_key(pts[a]), kb = pair_key(pts[b]);
    if (ka != kb) return ka < kb;
    return pts[a].ijk < pts[b].ijk;
  });
  std::vector<Vec3> out(n);
  for (size_t k = 0; k < n; ++k) {
    const Vec3& p = pts[idx[k]].p;
    out[k] = p.normalized() * radius((double(k) + 0.5) / double(n));
  }
  return out;
}

std::vector<Vec3> place_lattice_sphere(size_t n, double R, double offset) {
  const double d = std::cbrt(4 * M_PI * R * R * R / (3 * double(n)));
  const int m = int(std::ceil(R / d)) + 2;
  struct Point {
    Vec3 x;
    double r2;
    int64_t index;
  };
  std::vector<Point> pts;
  for (int i = -m; i <= m; ++i)
    for (int j = -m; j <= m; ++j)
      for (int k = -m; k <= m; ++k) {
        const Vec3 x = d * Vec3(i + offset, j + offset, k + offset);
        pts.push_back({x, x.squaredNorm(), (int64_t(i + m) * (2 * m + 1) + (j + m)) * (2 * m + 1) + (k + m)});
      }
  if (pts.size() < n) throw std::logic_error("place_lattice_sphere: lattice too small");
  std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) {
    return a.r2 != b.r2 ? a.r2 < b.r2 : a.index < b.index;
  });
  std::vector<Vec3> out(n);
  for (size_t k = 0; k < n; ++k) out[k] = pts[k].x;
  return out;
}

std::vector<Vec3> place_random(size_t n, const RadiusOfMassFraction& radius, gsl_rng* rng) {
  std::vector<Vec3> out(n);
  for (size_t k = 0; k < n; ++k) {
    double q = gsl_rng_uniform_pos(rng);
    out[k] = random_direction(rng) * radius(q);
  }
  return out;
}

double ks_distance(const std::vector<Vec3>& pos, const std::function<double(double r)>& cdf) {
  std::vector<double> r(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) r[i] = pos[i].norm();
  std::sort(r.begin(), r.end());
  const double n = double(r.size());
  double d = 0;
  for (size_t i = 0; i < r.size(); ++i) {
    const double f = cdf(r[i]);
    d = std::max({d, std::fabs(f - double(i) / n), std::fabs(double(i + 1) / n - f)});
  }
  return d;
}

}  // namespace protogal
