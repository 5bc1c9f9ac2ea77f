#include "pm.hpp"

#include <fftw3.h>

#include <cmath>
#include <complex>

#include "error.hpp"

namespace protogal {

struct ParticleMesh::Workspace {
  std::vector<double> rho;
  std::vector<std::complex<double>> modes, phi_k, work;
  std::vector<std::vector<double>> grids;  ///< a_x, a_y, a_z and the potential
  std::vector<double> window;              ///< W per signed mode number m, at index m mod n
  fftw_plan r2c = nullptr;
  std::array<fftw_plan, 4> c2r{};
};

void ParticleMesh::WorkspaceDeleter::operator()(Workspace* w) const {
  if (w->r2c) fftw_destroy_plan(w->r2c);
  for (fftw_plan p : w->c2r)
    if (p) fftw_destroy_plan(p);
  delete w;
}

ParticleMesh::ParticleMesh(int n, double box, double G, double split, MeshAssignment scheme)
    : n_(n), box_(box), G_(G), split_(split), scheme_(scheme) {
  if (n < 4 || n % 2) throw InputError("Gravity:pm_mesh must be even and at least 4");
  if (!(box > 0)) throw InputError("the particle mesh needs a periodic box (BoxSize > 0)");
  ws_.reset(new Workspace);
  Workspace& w = *ws_;
  const size_t cells = size_t(n) * n * n, nk = size_t(n) * n * (n / 2 + 1);
  w.rho.assign(cells, 0.0);
  w.modes.assign(nk, 0.0);
  w.phi_k.assign(nk, 0.0);
  w.work.assign(nk, 0.0);
  w.grids.assign(4, std::vector<double>(cells, 0.0));
  w.window.resize(n);
  for (int m = 0; m < n; ++m) w.window[m] = assignment_window(m <= n / 2 ? m : m - n, n, scheme);
  // FFTW_ESTIMATE plans without touching the arrays.
  w.r2c = fftw_plan_dft_r2c_3d(n, n, n, w.rho.data(), reinterpret_cast<fftw_complex*>(w.modes.data()), FFTW_ESTIMATE);
  for (int c = 0; c < 4; ++c)
    w.c2r[c] = fftw_plan_dft_c2r_3d(n, n, n, reinterpret_cast<fftw_complex*>(w.work.data()), w.grids[c].data(),
                                    FFTW_ESTIMATE);
}

void ParticleMesh::add_long_range(const ParticleStore& p, const std::vector<uint32_t>& which, std::vector<Vec3>& acc,
                                  std::vector<double>& pot, const ProcessGroup& processes) const {
  Workspace& w = *ws_;
  const int n = n_;
  const size_t cells = size_t(n) * n * n;
  double mass = p.total_mass();
  // rho - rho_mean = rho_mean delta: the uniform background has no force.
  if (processes.size() == 1) {
    assign_density_contrast(p, {}, box_, n, scheme_, 0, w.rho);
  } else {
    assign_mass(p, {}, box_, n, scheme_, 0, w.rho);
    processes.sum_in_rank_order(w.rho);
    mass = processes.in_rank_order(0.0, [&](double s) { return s + mass; });
    to_density_contrast(w.rho, mass);
  }
  const double mean_density = mass / (box_ * box_ * box_);
  fftw_execute(w.r2c);
  auto window = [&](int m) { return w.window[m < 0 ? m + n : m]; };
  const double kf = 2 * M_PI / box_, norm = 1.0 / double(cells);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l <= n / 2; ++l) {
        const int mi = i <= n / 2 ? i : i - n, mj = j <= n / 2 ? j : j - n;
        const double k2 = kf * kf * double(mi * mi + mj * mj + l * l);
        const size_t idx = (size_t(i) * n + j) * (n / 2 + 1) + l;
        if (k2 == 0) {
          w.phi_k[idx] = 0;
          continue;
        }
        const double win = window(mi) * window(mj) * window(l);
        w.phi_k[idx] = w.modes[idx] * (-4 * M_PI * G_ * mean_density * norm * std::exp(-k2 * split_ * split_) /
                                       (k2 * win * win));
      }
  // The three components of -grad phi (i k phi_k, the Nyquist planes dropped as odd
  // derivatives must) and the potential, each back to real space.
  for (int c = 0; c < 4; ++c) {
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int l = 0; l <= n / 2; ++l) {
          const size_t idx = (size_t(i) * n + j) * (n / 2 + 1) + l;
          if (c == 3) {
            w.work[idx] = w.phi_k[idx];
            continue;
          }
          const int m = c == 0 ? i : c == 1 ? j : l;
          const int signed_m = (c == 2 || m <= n / 2) ? m : m - n;
          const double k = (m == n / 2) ? 0.0 : kf * signed_m;
          w.work[idx] = std::complex<double>(0, -k) * w.phi_k[idx];  // a = -grad phi
        }
    fftw_execute(w.c2r[c]);
  }
#pragma omp parallel for schedule(static)
  for (size_t m = 0; m < which.size(); ++m) {
    const uint32_t i = which[m];
    double v[4];
    mesh_interpolate(w.grids, n, box_, p.pos[i], scheme_, v);
    for (int d = 0; d < 3; ++d) acc[i][d] += v[d];
    pot[i] += v[3];
  }
}

}  // namespace protogal
