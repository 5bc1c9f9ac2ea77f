// The one particle store: structure of arrays, particles ordered by type (gas first),
// so the tree, the physics modules and the snapshot writer all see the same arrays.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace protogal {

using Vec3 = Eigen::Vector3d;
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are read as packed doubles");

/// A Vec3 array as packed x, y, z doubles (for loops that vectorise); valid when empty.
inline const double* packed_doubles(const std::vector<Vec3>& v) { return reinterpret_cast<const double*>(v.data()); }

/// GADGET particle types: 0 gas, 1 dark matter, 2-3 extra collisionless, 4 stars, 5 BH.
inline constexpr int num_types = 6;
inline constexpr int type_gas = 0;
inline constexpr int type_dm = 1;

struct ParticleStore {
  std::vector<uint8_t> type;
  std::vector<uint64_t> id;
  std::vector<double> mass;
  std::vector<Vec3> pos;   ///< internal length units (comoving in cosmological runs)
  std::vector<Vec3> vel;   ///< internal velocity units
  std::vector<Vec3> acc;   ///< internal units, from the last force computation
  std::vector<double> pot; ///< specific potential, internal units (excludes self-energy)
  std::vector<uint8_t> softening_class;  ///< index into the per-class softening table
  std::vector<int8_t> time_bin;          ///< -1 until the integrator assigns one

  // Gas fields: valid for the first count(type_gas) particles.
  std::vector<double> internal_energy;   ///< specific, internal units
  std::vector<double> density;
  std::vector<double> smoothing_length;  ///< h; the kernel support is 2h
  std::vector<double> internal_energy_rate;  ///< du/dt from the last force computation
  std::vector<double> grad_h_omega;      ///< Omega = 1 + h/(3 rho) d rho/dh
  std::vector<double> velocity_divergence;
  std::vector<double> velocity_curl;     ///< |curl v|
  std::vector<double> signal_velocity;   ///< largest pair signal velocity seen in the last force loop

  size_t size() const { return id.size(); }
  size_t count(int t) const;
  /// Number of particles of each type, in store order.
  std::array<uint64_t, num_types> counts() const;
  /// Every gas-only array, for code that treats them alike (resizing, checkpoints).
  std::vector<std::vector<double>*> gas_arrays() {
    return {&internal_energy, &density, &smoothing_length, &internal_energy_rate, &grad_h_omega,
            &velocity_divergence, &velocity_curl, &signal_velocity};
  }
  /// f(this store's array, the same array of `other`, gas_only) for every array: code that
  /// moves particles between stores names no field.
  template <class F>
  void zip_arrays(ParticleStore& other, F&& f) {
    f(type, other.type, false);
    f(id, other.id, false);
    f(mass, other.mass, false);
    f(pos, other.pos, false);
    f(vel, other.vel, false);
    f(acc, other.acc, false);
    f(pot, other.pot, false);
    f(softening_class, other.softening_class, false);
    f(time_bin, other.time_bin, false);
    const auto mine = gas_arrays(), theirs = other.gas_arrays();
    for (size_t k = 0; k < mine.size(); ++k) f(*mine[k], *theirs[k], true);
  }
  /// Resizes every array; gas arrays get `n_gas` entries.
  void resize(size_t n, size_t n_gas);
  /// Throws std::logic_error if arrays disagree in length or types are out of order.
  void check_consistent() const;
  double total_mass() const;
  /// Summed in store order (the same bits for any thread count); zero for an empty store.
  Vec3 centre_of_mass() const;
  /// What centre_of_mass divides: sum m x and sum m, in store order (sums over processes
  /// add these).
  std::pair<Vec3, double> mass_moment() const;
  /// Removes the particles with drop[i] != 0, keeping the order of the others (and so the
  /// type order). The one place where the store shrinks (merging), between steps.
  void remove_marked(const std::vector<uint8_t>& drop);
  /// Reorders the particles: the new particle k is the old `order[k]`, a permutation that
  /// keeps the type order (the gas's places among the gas).
  void permute(const std::vector<uint32_t>& order);
};

}  // namespace protogal
