#include "mesh.hpp"

#include <fftw3.h>

#include <cmath>
#include <complex>

#include "error.hpp"

namespace protogal {

MeshAssignment mesh_assignment(const std::string& name) {
  if (name == "cic") return MeshAssignment::cic;
  if (name == "tsc") return MeshAssignment::tsc;
  throw InputError("unknown mesh assignment '" + name + "' (expected cic or tsc)");
}

namespace {

size_t wrap(long long i, int n) { return size_t(((i % n) + n) % n); }

/// The cells and weights one particle gives along one axis: u is its position in cells.
int axis_weights(double u, MeshAssignment scheme, long long& first, double w[3]) {
  if (scheme == MeshAssignment::cic) {
    const double f = std::floor(u);
    first = static_cast<long long>(f);
    w[1] = u - f;
    w[0] = 1 - w[1];
    return 2;
  }
  // TSC: the nearest cell centre and its two neighbours (cell i's centre is at u = i).
  const double c = std::floor(u + 0.5), d = u - c;
  first = static_cast<long long>(c) - 1;
  w[0] = 0.5 * (0.5 - d) * (0.5 - d);
  w[1] = 0.75 - d * d;
  w[2] = 0.5 * (0.5 + d) * (0.5 + d);
  return 3;
}

}  // namespace

double assignment_window(int m, int n, MeshAssignment scheme) {
  if (m == 0) return 1.0;
  const double arg = M_PI * m / n;
  return std::pow(std::sin(arg) / arg, scheme == MeshAssignment::cic ? 2 : 3);
}

std::vector<std::complex<double>> mesh_modes(const std::vector<double>& field, int n) {
  std::vector<double> x(field.size());
  std::vector<std::complex<double>> dk(size_t(n) * n * (n / 2 + 1));
  fftw_plan plan = fftw_plan_dft_r2c_3d(n, n, n, x.data(), reinterpret_cast<fftw_complex*>(dk.data()), FFTW_ESTIMATE);
  x = field;  // planning may use the array, so it is filled after
  fftw_execute(plan);
  fftw_destroy_plan(plan);
  return dk;
}

std::vector<std::complex<double>> interlaced_modes(const ParticleStore& p, const std::vector<uint32_t>& which,
                                                   double box, int n, MeshAssignment scheme) {
  // The second mesh samples the particles half a cell further on; its modes, moved back by
  // that phase, carry the images of odd order with the opposite sign, and the mean of the
  // two cancels them (Hockney & Eastwood 1981; Sefusatti et al. 2016).
  std::vector<std::complex<double>> a = mesh_modes(density_contrast(p, which, box, n, scheme), n);
  const std::vector<std::complex<double>> b = mesh_modes(density_contrast(p, which, box, n, scheme, 0.5 * box / n), n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l <= n / 2; ++l) {
        const int mi = i <= n / 2 ? i : i - n, mj = j <= n / 2 ? j : j - n;
        const double phase = -M_PI * (mi + mj + l) / n;  // k . (h/2)(1, 1, 1)
        const size_t idx = (size_t(i) * n + j) * (n / 2 + 1) + l;
        a[idx] = 0.5 * (a[idx] + b[idx] * std::polar(1.0, phase));
      }
  return a;
}

std::vector<double> density_contrast(const ParticleStore& p, const std::vector<uint32_t>& which, double box, int n,
                                     MeshAssignment scheme, double offset) {
  std::vector<double> rho(size_t(n) * n * n);
  assign_density_contrast(p, which, box, n, scheme, offset, rho);
  return rho;
}

void to_density_contrast(double* rho, double total, int n, const MeshSlab& slab) {
  if (!(total > 0)) throw InputError("no particle mass to put on the mesh");
  const double mean = total / (double(n) * n * n);
  for (int x = 0; x < slab.planes; ++x)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l < n; ++l) {
        double& r = rho[(size_t(x) * n + j) * slab.stride + l];
        r = r / mean - 1;
      }
}

Stencil mesh_stencil(const Vec3& x, double box, int n, MeshAssignment scheme, double offset) {
  Stencil s;
  long long first[3];
  for (int d = 0; d < 3; ++d) {
    const double y = x[d] - offset, u = y - box * std::floor(y / box);
    s.width = axis_weights(u / box * n, scheme, first[d], s.w[d]);
  }
  for (int d = 0; d < 3; ++d)
    for (int a = 0; a < s.width; ++a) s.cell[d][a] = wrap(first[d] + a, n);
  return s;
}

void add_to_slab(const Stencil& s, double mass, int n, const MeshSlab& slab, double* rho) {
  for (int a = 0; a < s.width; ++a) {
    const long long plane = (long long)s.cell[0][a] - slab.first;
    if (plane < 0 || plane >= slab.planes) continue;
    for (int b = 0; b < s.width; ++b)
      for (int c = 0; c < s.width; ++c)
        rho[(size_t(plane) * n + s.cell[1][b]) * slab.stride + s.cell[2][c]] += mass * s.w[0][a] * s.w[1][b] * s.w[2][c];
  }
}

void interpolate_in_slab(const Stencil& s, const double* const* fields, int nfields, int n, const MeshSlab& slab,
                         double* values) {
  for (int f = 0; f < nfields; ++f) {
    const double* field = fields[f];
    double v = 0;
    for (int a = 0; a < s.width; ++a) {
      const long long plane = (long long)s.cell[0][a] - slab.first;
      if (plane < 0 || plane >= slab.planes) continue;
      for (int b = 0; b < s.width; ++b)
        for (int c = 0; c < s.width; ++c)
          v += s.w[0][a] * s.w[1][b] * s.w[2][c] * field[(size_t(plane) * n + s.cell[1][b]) * slab.stride + s.cell[2][c]];
    }
    values[f] = v;
  }
}

namespace {

/// The mass of the particles on the cells, unnormalised, into `rho`; returns the total.
double assign_mass(const ParticleStore& p, const std::vector<uint32_t>& which, double box, int n,
                   MeshAssignment scheme, double offset, std::vector<double>& rho) {
  if (n < 2) throw InputError("the mesh needs at least 2 cells a side");
  if (!(box > 0)) throw InputError("the mesh needs a box side > 0");
  rho.assign(size_t(n) * n * n, 0.0);
  const size_t count = which.empty() ? p.size() : which.size();
  double total = 0;
  for (size_t m = 0; m < count; ++m) {
    const uint32_t i = which.empty() ? uint32_t(m) : which[m];
    add_to_slab(mesh_stencil(p.pos[i], box, n, scheme, offset), p.mass[i], n, MeshSlab{0, n, size_t(n)}, rho.data());
    total += p.mass[i];
  }
  return total;
}

}  // namespace

void assign_density_contrast(const ParticleStore& p, const std::vector<uint32_t>& which, double box, int n,
                             MeshAssignment scheme, double offset, std::vector<double>& rho) {
  const double total = assign_mass(p, which, box, n, scheme, offset, rho);
  to_density_contrast(rho.data(), total, n, MeshSlab{0, n, size_t(n)});
}

std::vector<PowerEstimate> mesh_power(const std::vector<std::complex<double>>& dk, int n, double box,
                                      MeshAssignment scheme, double shot_noise) {
  const double kf = 2 * M_PI / box, volume = box * box * box, norm = 1.0 / (double(n) * n * n);
  const int bins = n / 2;
  std::vector<PowerEstimate> out(bins);
  std::vector<double> ksum(bins, 0), weight(bins, 0);
  auto window = [&](int m) { return assignment_window(m, n, scheme); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l <= n / 2; ++l) {
        const int mi = i <= n / 2 ? i : i - n, mj = j <= n / 2 ? j : j - n;
        const double kk = std::sqrt(double(mi * mi + mj * mj + l * l));
        const int b = static_cast<int>(std::floor(kk + 0.5)) - 1;  // bin b holds |m| in [b + 0.5, b + 1.5)
        if (b < 0 || b >= bins) continue;
        // Each stored mode stands for itself and its conjugate, except on the l = 0 and n/2
        // planes, where both are stored.
        const double w = (l == 0 || l == n / 2) ? 1.0 : 2.0;
        const double win = window(mi) * window(mj) * window(l);
        const double p = std::norm(dk[(size_t(i) * n + j) * (n / 2 + 1) + l] * norm) * volume / (win * win);
        out[b].power += w * p;
        ksum[b] += w * kk * kf;
        weight[b] += w;
      }
  for (int b = 0; b < bins; ++b) {
    if (weight[b] == 0) continue;
    out[b].power = out[b].power / weight[b] - shot_noise;
    out[b].shot_noise = shot_noise;
    out[b].k = ksum[b] / weight[b];
    out[b].modes = static_cast<uint64_t>(weight[b] / 2);
  }
  return out;
}

std::vector<PowerEstimate> particle_power(const ParticleStore& p, const std::vector<uint32_t>& which, double box,
                                          int n, MeshAssignment scheme, int fold, int levels,
                                          bool subtract_shot_noise) {
  if (fold < 2 && levels > 1) throw InputError("folding needs a factor of at least 2");
  double m1 = 0, m2 = 0;
  const size_t count = which.empty() ? p.size() : which.size();
  for (size_t m = 0; m < count; ++m) {
    const double mass = p.mass[which.empty() ? m : which[m]];
    m1 += mass;
    m2 += mass * mass;
  }
  std::vector<PowerEstimate> out;
  double k_done = 0, folded = box;
  for (int level = 0; level < levels; ++level, folded /= fold) {
    // Folding maps the box onto a box F times smaller: its modes are those of the full box
    // at F times the wavenumbers, and the shot noise is that of the same particles in it.
    const double noise = subtract_shot_noise ? m2 / (m1 * m1) * folded * folded * folded : 0.0;
    const auto est = mesh_power(interlaced_modes(p, which, folded, n, scheme), n, folded, scheme, noise);
    const double k_nyquist = M_PI * n / folded;
    const double k_top = level + 1 < levels ? 0.5 * k_nyquist : k_nyquist;
    for (const auto& e : est)
      if (e.modes > 0 && e.k >= k_done && e.k < k_top) out.push_back(e);
    k_done = k_top;
  }
  return out;
}

}  // namespace protogal
