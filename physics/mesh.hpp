// Particles on a periodic mesh and the power spectrum of the result (docs/physics.md#power-spectrum):
// cloud-in-cell or triangular-shaped-cloud assignment, FFTW transforms, the assignment
// window divided out, Poisson shot noise removed, and folding to reach beyond the mesh's
// Nyquist frequency (Jenkins et al. 1998). Shared by protogal-power and the checks of the
// box initial conditions; the particle-mesh force of TreePM builds on the same assignment.
#pragma once
#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include "particles.hpp"

namespace protogal {

enum class MeshAssignment { cic, tsc };
/// "cic" or "tsc"; InputError otherwise.
MeshAssignment mesh_assignment(const std::string& name);

/// The density contrast rho / rho_mean - 1 on n^3 cells of a periodic box of side `box`
/// (row-major, cell (i, j, l) at (i, j, l) box / n), from the particles `which` (all when
/// empty). Positions are taken modulo the box, so a folded box is `box / F`; with `offset`
/// the mesh's points sit that much further along every axis.
std::vector<double> density_contrast(const ParticleStore& p, const std::vector<uint32_t>& which, double box, int n,
                                     MeshAssignment scheme, double offset = 0);
/// The same into `rho` (sized n^3), for a caller that keeps its mesh between calls.
void assign_density_contrast(const ParticleStore& p, const std::vector<uint32_t>& which, double box, int n,
                             MeshAssignment scheme, double offset, std::vector<double>& rho);
/// The assignment's Fourier window along one axis for the integer wavenumber m of an n-cell
/// mesh: [sin(pi m / n) / (pi m / n)]^p, p = 2 (CIC) or 3 (TSC).
double assignment_window(int m, int n, MeshAssignment scheme);
/// The modes (FFTW's r2c layout, unnormalised) of a real field on n^3 cells.
std::vector<std::complex<double>> mesh_modes(const std::vector<double>& field, int n);
/// The modes of the particles' density contrast from two interlaced meshes, which cancels
/// the aliased images of odd order.
std::vector<std::complex<double>> interlaced_modes(const ParticleStore& p, const std::vector<uint32_t>& which,
                                                   double box, int n, MeshAssignment scheme);

/// The cells one particle's assignment touches and their weights along each axis (`width`
/// a side, the cells wrapped into the mesh); `offset` as density_contrast's.
struct Stencil {
  int width = 0;
  size_t cell[3][3];
  double w[3][3];
};
Stencil mesh_stencil(const Vec3& x, double box, int n, MeshAssignment scheme, double offset = 0);
/// The planes [first, first + planes) of the first axis of an n^3 mesh, stored plane after
/// plane with rows of `stride` values (n for a whole mesh, 2 (n/2 + 1) for FFTW's padded
/// slabs on several processes).
struct MeshSlab {
  int first = 0, planes = 0;
  size_t stride = 0;
};
/// rho / mean - 1 on the slab's cells, mean = total / n^3 (the padding of its rows untouched).
void to_density_contrast(double* rho, double total, int n, const MeshSlab& slab);
/// Adds `mass` with the stencil's weights to the cells of `rho` that lie in the slab.
void add_to_slab(const Stencil& s, double mass, int n, const MeshSlab& slab, double* rho);
/// values[f]: the stencil's weighted sum of fields[f] over the cells in the slab, with the
/// weights of the assignment (so that interpolation and assignment are one operator); over
/// a whole mesh, the value at the particle.
void interpolate_in_slab(const Stencil& s, const double* const* fields, int nfields, int n, const MeshSlab& slab,
                         double* values);

struct PowerEstimate {
  double k = 0;      ///< mean |k| of the bin's modes
  double power = 0;  ///< P(k), in box-length^3 units, window and (optionally) shot noise removed
  double shot_noise = 0;
  uint64_t modes = 0;  ///< independent modes (Hermitian pairs counted once)
};

/// P(k) from the modes of a density contrast on n^3 cells, in bins of width 2 pi / box from
/// the fundamental up to the Nyquist frequency, the assignment's window divided out;
/// `shot_noise` (box^3 / N for N equal masses) is subtracted.
std::vector<PowerEstimate> mesh_power(const std::vector<std::complex<double>>& modes, int n, double box,
                                      MeshAssignment scheme, double shot_noise);

/// The power spectrum of particles (interlaced meshes): the estimate up to half the mesh's
/// Nyquist frequency, then
/// that of the box folded `fold`, `fold^2`, ... times (`levels` in all), each over the next
/// range of k. Shot noise sum(m^2) / (sum m)^2 box^3 is removed when `subtract_shot_noise`.
std::vector<PowerEstimate> particle_power(const ParticleStore& p, const std::vector<uint32_t>& which, double box,
                                          int n, MeshAssignment scheme, int fold, int levels,
                                          bool subtract_shot_noise);

}  // namespace protogal
