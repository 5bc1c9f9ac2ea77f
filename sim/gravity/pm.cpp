#include "pm.hpp"

#include <fftw3.h>

#include <cmath>
#include <complex>

#include "error.hpp"

namespace protogal {

ParticleMesh::ParticleMesh(int n, double box, double G, double split, MeshAssignment scheme)
    : n_(n), box_(box), G_(G), split_(split), scheme_(scheme) {
  if (n < 4 || n % 2) throw InputError("Gravity:pm_mesh must be even and at least 4");
  if (!(box > 0)) throw InputError("the particle mesh needs a periodic box (BoxSize > 0)");
}

void ParticleMesh::add_long_range(const ParticleStore& p, const std::vector<uint32_t>& which, std::vector<Vec3>& acc,
                                  std::vector<double>& pot) const {
  const int n = n_;
  const size_t cells = size_t(n) * n * n, nk = size_t(n) * n * (n / 2 + 1);
  const double mean_density = p.total_mass() / (box_ * box_ * box_);
  // rho - rho_mean = rho_mean delta: the uniform background has no force.
  const std::vector<std::complex<double>> delta_k = mesh_modes(density_contrast(p, {}, box_, n, scheme_), n);
  auto window = [&](int m) { return assignment_window(m, n, scheme_); };
  const double kf = 2 * M_PI / box_, norm = 1.0 / double(cells);
  std::vector<std::complex<double>> phi_k(nk);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l <= n / 2; ++l) {
        const int mi = i <= n / 2 ? i : i - n, mj = j <= n / 2 ? j : j - n;
        const double k2 = kf * kf * double(mi * mi + mj * mj + l * l);
        const size_t idx = (size_t(i) * n + j) * (n / 2 + 1) + l;
        if (k2 == 0) continue;
        const double w = window(mi) * window(mj) * window(l);
        phi_k[idx] = delta_k[idx] * (-4 * M_PI * G_ * mean_density * norm * std::exp(-k2 * split_ * split_) /
                                     (k2 * w * w));
      }
  // The potential and the three components of -grad phi (i k phi_k, the Nyquist planes
  // dropped as odd derivatives must), each back to real space.
  std::vector<double> field(cells);
  std::vector<std::complex<double>> work(nk);
  fftw_plan c2r = fftw_plan_dft_c2r_3d(n, n, n, reinterpret_cast<fftw_complex*>(work.data()), field.data(),
                                       FFTW_ESTIMATE);
  std::vector<std::vector<double>> grids(4);
  for (int c = 0; c < 4; ++c) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int l = 0; l <= n / 2; ++l) {
          const size_t idx = (size_t(i) * n + j) * (n / 2 + 1) + l;
          if (c == 3) {
            work[idx] = phi_k[idx];
            continue;
          }
          const int m = c == 0 ? i : c == 1 ? j : l;
          const int signed_m = (c == 2 || m <= n / 2) ? m : m - n;
          const double k = (m == n / 2) ? 0.0 : kf * signed_m;
          work[idx] = std::complex<double>(0, -k) * phi_k[idx];  // a = -grad phi
        }
    fftw_execute(c2r);
    grids[c] = field;
  }
  fftw_destroy_plan(c2r);
#pragma omp parallel for schedule(static)
  for (size_t m = 0; m < which.size(); ++m) {
    const uint32_t i = which[m];
    for (int d = 0; d < 3; ++d) acc[i][d] += mesh_interpolate(grids[d], n, box_, p.pos[i], scheme_);
    pot[i] += mesh_interpolate(grids[3], n, box_, p.pos[i], scheme_);
  }
}

}  // namespace protogal
