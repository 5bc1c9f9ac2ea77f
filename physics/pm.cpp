#include "pm.hpp"

#include <fftw3.h>
#ifdef PROTOGAL_HAVE_MPI
#include <fftw3-mpi.h>
#endif

#include <algorithm>
#include <cmath>
#include <complex>

#include "domain.hpp"
#include "error.hpp"

namespace protogal {

/// The meshes of one process holding all of them (`slab` the whole mesh), or of its slab of
/// planes on several processes (FFTW's MPI transforms, real rows padded to 2 (n/2 + 1)).
struct ParticleMesh::Workspace {
  MeshSlab slab;
  std::vector<int> plane_owner;  ///< several processes: the process holding each plane
  std::vector<double> rho;
  std::vector<std::complex<double>> modes, work;  ///< modes: the density's, then in place the potential's
  std::vector<double> field;   ///< a_x, a_y, a_z and the potential in turn, each interpolated before the next
  std::vector<double> window;  ///< W per signed mode number m, at index m mod n
  fftw_plan r2c = nullptr, c2r = nullptr;
};

void ParticleMesh::WorkspaceDeleter::operator()(Workspace* w) const {
  if (w->r2c) fftw_destroy_plan(w->r2c);
  if (w->c2r) fftw_destroy_plan(w->c2r);
  delete w;
}

ParticleMesh::ParticleMesh(int n, double box, double G, double split, MeshAssignment scheme)
    : n_(n), box_(box), G_(G), split_(split), scheme_(scheme) {
  if (n < 4 || n % 2) throw InputError("Gravity:pm_mesh must be even and at least 4");
  if (!(box > 0)) throw InputError("the particle mesh needs a periodic box (BoxSize > 0)");
}

ParticleMesh::Workspace& ParticleMesh::workspace(const ProcessGroup& processes) const {
  if (ws_) return *ws_;
  ws_.reset(new Workspace);
  Workspace& w = *ws_;
  const int n = n_;
  w.window.resize(n);
  for (int m = 0; m < n; ++m) w.window[m] = assignment_window(m <= n / 2 ? m : m - n, n, scheme_);
  if (processes.size() == 1) {
    const size_t cells = size_t(n) * n * n, nk = size_t(n) * n * (n / 2 + 1);
    w.slab = MeshSlab{0, n, size_t(n)};
    w.rho.assign(cells, 0.0);
    w.modes.assign(nk, 0.0);
    w.work.assign(nk, 0.0);
    w.field.assign(cells, 0.0);
    // FFTW_ESTIMATE plans without touching the arrays.
    w.r2c = fftw_plan_dft_r2c_3d(n, n, n, w.rho.data(), reinterpret_cast<fftw_complex*>(w.modes.data()), FFTW_ESTIMATE);
    w.c2r = fftw_plan_dft_c2r_3d(n, n, n, reinterpret_cast<fftw_complex*>(w.work.data()), w.field.data(), FFTW_ESTIMATE);
    return w;
  }
#ifdef PROTOGAL_HAVE_MPI
  // A slab of planes on each process (FFTW chooses them); every process plans together.
  static const bool fftw_mpi_ready = (fftw_mpi_init(), true);
  (void)fftw_mpi_ready;
  ptrdiff_t planes = 0, first = 0;
  const ptrdiff_t complex_cells = fftw_mpi_local_size_3d(n, n, n / 2 + 1, MPI_COMM_WORLD, &planes, &first);
  w.slab = MeshSlab{int(first), int(planes), size_t(2 * (n / 2 + 1))};
  w.rho.assign(2 * size_t(complex_cells), 0.0);
  w.modes.assign(size_t(complex_cells), 0.0);
  w.work.assign(size_t(complex_cells), 0.0);
  w.field.assign(2 * size_t(complex_cells), 0.0);
  w.r2c = fftw_mpi_plan_dft_r2c_3d(n, n, n, w.rho.data(), reinterpret_cast<fftw_complex*>(w.modes.data()),
                                   MPI_COMM_WORLD, FFTW_ESTIMATE);
  w.c2r = fftw_mpi_plan_dft_c2r_3d(n, n, n, reinterpret_cast<fftw_complex*>(w.work.data()), w.field.data(),
                                   MPI_COMM_WORLD, FFTW_ESTIMATE);
  const std::vector<int64_t> firsts = processes.all_gather(std::vector<int64_t>{int64_t(first)});
  const std::vector<int64_t> counts = processes.all_gather(std::vector<int64_t>{int64_t(planes)});
  w.plane_owner.assign(size_t(n), 0);
  for (int r = 0; r < processes.size(); ++r)
    for (int64_t x = firsts[size_t(r)]; x < firsts[size_t(r)] + counts[size_t(r)]; ++x) w.plane_owner[size_t(x)] = r;
#endif
  return w;
}

namespace {
/// A particle's position and mass, sent to the processes whose planes its stencil touches.
struct MeshMass {
  double x[3], m;
};
/// What the planes of one process give a particle: acceleration and potential.
struct MeshValues {
  double v[4];
};
}  // namespace

void ParticleMesh::add_long_range(const ParticleStore& p, const std::vector<uint32_t>& which, std::vector<Vec3>& acc,
                                  std::vector<double>& pot, const ProcessGroup& processes) const {
  Workspace& w = workspace(processes);
  const int n = n_;
  const MeshSlab slab = w.slab;
  const bool several = processes.size() > 1;
  double mass = p.total_mass();
  // Several processes: each particle goes to the processes that hold a plane of its stencil
  // (one, or two at a slab's edge), ordered by destination; `sent` its index there.
  std::vector<MeshMass> arrived;
  std::vector<uint32_t> sent;
  std::vector<size_t> send_counts, arrived_counts;
  if (several) {
    std::vector<int> dest;
    std::vector<uint32_t> particle;
    for (size_t i = 0; i < p.size(); ++i) {
      const Stencil st = mesh_stencil(p.pos[i], box_, n, scheme_);
      const size_t first = dest.size();
      for (int a = 0; a < st.width; ++a) {
        const int r = w.plane_owner[st.cell[0][a]];
        if (std::find(dest.begin() + long(first), dest.end(), r) != dest.end()) continue;
        dest.push_back(r);
        particle.push_back(uint32_t(i));
      }
    }
    const std::vector<size_t> place = places_by_destination(dest, processes.size(), send_counts);
    std::vector<MeshMass> by_destination(dest.size());
    sent.resize(dest.size());
    for (size_t k = 0; k < dest.size(); ++k) {
      const uint32_t i = particle[k];
      by_destination[place[k]] = MeshMass{{p.pos[i][0], p.pos[i][1], p.pos[i][2]}, p.mass[i]};
      sent[place[k]] = i;
    }
    arrived = processes.all_to_all(by_destination, send_counts, &arrived_counts);
    std::fill(w.rho.begin(), w.rho.end(), 0.0);
    for (const MeshMass& a : arrived)
      add_to_slab(mesh_stencil(Vec3(a.x[0], a.x[1], a.x[2]), box_, n, scheme_), a.m, n, slab, w.rho.data());
    mass = processes.in_rank_order(0.0, [&](double s) { return s + mass; });
    to_density_contrast(w.rho.data(), mass, n, slab);
  } else {
    // rho - rho_mean = rho_mean delta: the uniform background has no force.
    assign_density_contrast(p, {}, box_, n, scheme_, 0, w.rho);
  }
  const double mean_density = mass / (box_ * box_ * box_);
  fftw_execute(w.r2c);
  auto window = [&](int m) { return w.window[m < 0 ? m + n : m]; };
  const double kf = 2 * M_PI / box_, norm = 1.0 / (double(n) * n * n);
  // The modes come in the slab's planes too (FFTW's transforms without transposition).
  const int mode_planes = slab.planes, first_mode = slab.first;
#pragma omp parallel for schedule(static)
  for (int ii = 0; ii < mode_planes; ++ii)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l <= n / 2; ++l) {
        const int i = first_mode + ii;
        const int mi = i <= n / 2 ? i : i - n, mj = j <= n / 2 ? j : j - n;
        const double k2 = kf * kf * double(mi * mi + mj * mj + l * l);
        const size_t idx = (size_t(ii) * n + j) * (n / 2 + 1) + l;
        if (k2 == 0) {
          w.modes[idx] = 0;
          continue;
        }
        const double win = window(mi) * window(mj) * window(l);
        w.modes[idx] *= -4 * M_PI * G_ * mean_density * norm * std::exp(-k2 * split_ * split_) / (k2 * win * win);
      }
  // The three components of -grad phi (i k phi, the Nyquist planes dropped as odd
  // derivatives must) and the potential, each back to real space and interpolated before
  // the next: one field held, not four.
  std::vector<MeshValues> parts(several ? arrived.size() : 0);  // several: what this process's planes give
  for (int c = 0; c < 4; ++c) {
#pragma omp parallel for schedule(static)
    for (int ii = 0; ii < mode_planes; ++ii)
      for (int j = 0; j < n; ++j)
        for (int l = 0; l <= n / 2; ++l) {
          const int i = first_mode + ii;
          const size_t idx = (size_t(ii) * n + j) * (n / 2 + 1) + l;
          if (c == 3) {
            w.work[idx] = w.modes[idx];
            continue;
          }
          const int m = c == 0 ? i : c == 1 ? j : l;
          const int signed_m = (c == 2 || m <= n / 2) ? m : m - n;
          const double k = (m == n / 2) ? 0.0 : kf * signed_m;
          w.work[idx] = std::complex<double>(0, -k) * w.modes[idx];  // a = -grad phi
        }
    fftw_execute(w.c2r);
    const double* field = w.field.data();
    if (!several) {
#pragma omp parallel for schedule(static)
      for (size_t m = 0; m < which.size(); ++m) {
        const uint32_t i = which[m];
        double v;
        interpolate_in_slab(mesh_stencil(p.pos[i], box_, n, scheme_), &field, 1, n, slab, &v);
        (c < 3 ? acc[i][c] : pot[i]) += v;
      }
      continue;
    }
    // Each process's planes' part of the interpolation goes back to the particle's process,
    // which adds the parts in rank order.
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < arrived.size(); ++k) {
      const MeshMass& a = arrived[k];
      interpolate_in_slab(mesh_stencil(Vec3(a.x[0], a.x[1], a.x[2]), box_, n, scheme_), &field, 1, n, slab,
                          &parts[k].v[c]);
    }
  }
  // The neutralising background's part of the potential, which the mesh's k = 0 mode
  // leaves out of the long range and the tree's truncated pairs out of the short range:
  // -rho_mean times the integral of -G erfc(r / 2 r_s) / r over all space, 4 pi G rho_mean
  // r_s^2. With it the potential has Ewald's zero mean over the box whatever the mesh.
  const double background = 4 * M_PI * G_ * mean_density * split_ * split_;
  if (several) {
    const std::vector<MeshValues> back = processes.all_to_all(parts, arrived_counts);
    std::vector<uint8_t> wanted(p.size(), 0);
    for (uint32_t i : which) wanted[i] = 1;
    for (size_t k = 0; k < back.size(); ++k) {
      const uint32_t i = sent[k];
      if (!wanted[i]) continue;
      for (int d = 0; d < 3; ++d) acc[i][d] += back[k].v[d];
      pot[i] += back[k].v[3];
    }
  }
  for (uint32_t i : which) pot[i] += background;
}

}  // namespace protogal
