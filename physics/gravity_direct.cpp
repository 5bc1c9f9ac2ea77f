#include "gravity_direct.hpp"

#include <algorithm>

#include "softening.hpp"

namespace protogal {

void gravity_direct(const std::vector<Vec3>& pos, const std::vector<double>& mass,
                    const std::vector<double>& support, double G,
                    const std::vector<uint32_t>& targets, std::vector<Vec3>& acc,
                    std::vector<double>& pot) {
  const size_t n = pos.size();
  acc.resize(n);
  pot.resize(n);
#pragma omp parallel for schedule(dynamic, 16)
  for (size_t t = 0; t < targets.size(); ++t) {
    const uint32_t i = targets[t];
    Vec3 a = Vec3::Zero();
    double phi = 0;
    for (size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const Vec3 d = pos[i] - pos[j];
      double f;
      const double pj = spline_potential_force(d.squaredNorm(), std::max(support[i], support[j]), f);
      phi += mass[j] * pj;
      a -= mass[j] * f * d;
    }
    acc[i] = G * a;
    pot[i] = G * phi;
  }
}

}  // namespace protogal
