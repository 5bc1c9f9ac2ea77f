// SPH density and smoothing length, the half of SPH that the simulator and the analysis
// tools share (docs/physics.md#sph): with the M4 kernel of support 2h,
//
//   rho_i   = sum_j m_j W(r_ij, h_i),  h_i set by (4 pi / 3) (2 h_i)^3 rho_i = N_ngb m_i
//   Omega_i = 1 + h_i / (3 rho_i) sum_j m_j dW/dh (r_ij, h_i)
//
// and the velocity divergence and curl at each particle. Targets are grouped by small tree
// nodes: a group shares one walk, each target filters the group's candidates.
// Comoving frames: positions, h and rho are comoving, the velocities w = a^2 dx/dt, and
// pairs use the physical relative velocity (w_i - w_j)/a + a H (x_i - x_j).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "frame.hpp"
#include "octree.hpp"
#include "particles.hpp"
#include "sph_neighbours.hpp"

namespace protogal {

struct SphDensityParams {
  double neighbours = 64;            ///< N_ngb: mass-weighted neighbour number in the 2h sphere
  double neighbour_tolerance = 1e-3; ///< |N_eff - N_ngb| <= tolerance * N_ngb
  double min_h_over_softening = 0;   ///< h >= this times the frame's gas softening (Plummer-equivalent)
};

/// Gas state at the current time (predicted for particles between their steps), indexed
/// like the store's gas particles. The integrator fills it before density and forces.
/// grad-h Omega is not predicted, so it is read from the store (the ghosts' from the halo).
struct SphState {
  std::vector<Vec3> v;        ///< velocity
  std::vector<double> u;      ///< specific internal energy
  std::vector<double> rho, h;
  void resize(size_t n);
  /// Room for exactly n entries (a growing resize alone may double every array).
  void reserve(size_t n);

 private:
  std::array<std::vector<double>*, 3> scalars() { return {&u, &rho, &h}; }
};

/// c = sqrt(gamma P / rho) of an ideal gas of specific energy u (a negative u counts as 0),
/// from gamma (gamma - 1), which loops hoist: the one expression of the sound speed, so that
/// the SPH passes agree bit for bit.
inline double ideal_gas_sound_speed(double gamma_gamma_minus_1, double u) {
  return std::sqrt(gamma_gamma_minus_1 * std::max(u, 0.0));
}

struct HydroStats {
  uint64_t density_iterations = 0, neighbour_pairs = 0;
  uint64_t not_converged = 0;  ///< particles whose h iteration stopped at the iteration cap
};

/// The listed gas particles (store indices), grouped by small tree nodes in tree order: the
/// targets that share one walk. One array holds every group's members, group g's in
/// [start[g], start[g + 1]): a vector a group made millions of allocations a step.
struct SphTargetGroups {
  std::vector<uint32_t> members, start{0};
  size_t size() const { return start.size() - 1; }
  std::span<const uint32_t> operator[](size_t g) const { return {members.data() + start[g], start[g + 1] - start[g]}; }
};
SphTargetGroups sph_target_groups(const Octree& tree, const std::vector<uint32_t>& active_gas);
/// The bounding box of a group of particles.
void bounding_box(const ParticleStore& p, std::span<const uint32_t> members, double lo[3], double hi[3]);

/// A starting h for gas that has none: from the mean density of the bounding box of the
/// first n_gas particles.
double starting_smoothing_length(const ParticleStore& p, size_t n_gas, double neighbours);

/// Solves h and rho for the listed gas particles (store indices < n_gas) with the tree's
/// current positions; sets density, smoothing_length, grad-h Omega, div v and |curl v|
/// in the store and in `now`. `now.h` of other particles is used for their supports. On
/// several processes `ghosts` is the tree of the other processes' gas near the targets,
/// whose state follows p's gas in `now` (SphNeighbours); it is not changed. Of the store
/// it reads only the types, positions and masses and writes only those five gas arrays
/// (protogal-map runs it on a store of just these).
HydroStats sph_density(ParticleStore& p, Octree& tree, const std::vector<uint32_t>& active_gas,
                       const SphDensityParams& prm, const Frame& frame, SphState& now,
                       const Octree* ghosts = nullptr);

/// Visits SPH pair-neighbour lists (sim/hydro finds them, the time-step limiter reads
/// them), possibly from several threads at once.
struct PairListVisitor {
  /// visit(i, list, n) for each listed particle i, with `list` the indices of its n
  /// neighbours (SphNeighbours: store indices, then on several processes the ghosts').
  std::function<void(uint32_t i, const uint32_t* list, size_t n)> visit;
  /// Optional: whether a group of listed particles (store indices) may go unvisited, given
  /// the indices of every particle that can be a neighbour of one of them (a
  /// superset of their lists); the lists themselves then need not be found.
  std::function<bool(std::span<const uint32_t> members, const std::vector<uint32_t>& candidates)> skip_group;
};
/// Calls a visitor with the pair-neighbour lists of every active gas particle.
using PairLists = std::function<void(const PairListVisitor& visit)>;

}  // namespace protogal
