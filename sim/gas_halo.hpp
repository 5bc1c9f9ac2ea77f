// SPH on several processes (issue 15, item 4): the gas one process's SPH passes need. Its
// own gas, in its store and tree, and copies ("ghosts") of the other processes' gas near its
// targets, in a tree of their own, their state appended to the own gas's: the SPH modules
// (sph_density, sph_forces) find neighbours in both trees (SphNeighbours). Each
// process sends boxes around its active gas, each with the distance within which it needs
// the others' particles, to the processes whose tree's root they may reach; each of those
// sends the gas of its own that lies that near
// (for the force pass also the gas whose own kernel reaches a box, as the pair criterion is
// r < max(2 h_i, 2 h_j)). The time-step limiter's bins go both ways along the same lists.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "kernel.hpp"
#include "octree.hpp"
#include "particles.hpp"
#include "processes.hpp"
#include "sph_density.hpp"

namespace protogal {

/// A box around some of a process's active gas and how far from it that gas needs neighbours.
struct GasTargetBox {
  double lo[3], hi[3];
  double radius;
};

/// The boxes around the active gas (store indices < n_gas) of the tree's nodes with at most
/// `max_particles` particles, each with radius `scale` times the largest support 2 h(i) of its
/// members; in tree order.
template <class H>
std::vector<GasTargetBox> gas_target_boxes(const ParticleStore& p, const Octree& tree,
                                           const std::vector<uint32_t>& active_gas, int max_particles, double scale,
                                           H&& h);

class GasHalo {
 public:
  /// Rebuilds the halo: this process's gas (`p`) and the other processes' gas within the
  /// radius of one of the boxes each published (`mine` are this process's), or with
  /// `symmetric` also the gas whose own support 2h reaches one. `state` is the state of this
  /// process's gas, indexed like `p`; the ghosts' state is appended to it (the entries after
  /// p's gas, replaced at the next exchange), so that the halo's indices are `state`'s and
  /// its own gas is not copied. `own_tree` is this process's tree over `p`; its SPH supports
  /// are set to 2 state.h.
  void exchange(const ParticleStore& p, SphState& state, Octree& own_tree, const std::vector<GasTargetBox>& mine,
                bool symmetric, const ProcessGroup& processes);

  /// The ghosts' tree: its store index g is the halo index own() + g.
  Octree tree;
  /// The ghosts' div v and |curl v| (their Balsara factors) and grad-h Omega, by ghost.
  std::vector<double> divergence, curl, omega;
  /// The own gas, the halo indices [0, own()) (the store's gas); the ghosts follow.
  size_t own() const { return own_; }
  /// Own gas and ghosts.
  size_t size() const { return own_ + ghost_index_.size(); }
  /// Where the SPH passes find neighbours: the own tree (over p) and the ghosts'.
  SphNeighbours neighbours(const Octree& own_tree) const { return {own_tree, &tree, uint32_t(own_)}; }
  /// What this process's exchanges of the halo cost so far (this run, not checkpointed):
  /// the scaling model's SPH terms (bench/processes_model.py).
  struct Counts {
    uint64_t bytes_sent = 0;          ///< the boxes, ghost records, bins and wanted bins it sent
    uint64_t ghosts_received = 0;     ///< ghost records it received, all exchanges
    double exchange_cpu_seconds = 0;  ///< CPU seconds of the exchange's own work, the calls to the others left out
  };
  const Counts& counts() const { return counts_; }
  /// Frees the ghosts (their tree, state terms and lists) until the next exchange; the
  /// counts are kept.
  void release() {
    const Counts kept = counts_;
    *this = GasHalo{};
    counts_ = kept;
  }

  /// The bins of the ghosts from their owners (`time_bin`, `step_end` of this process's gas
  /// indexed like `p`): for the limiter, the halo's bins and step ends, own then ghosts.
  void bins_of_ghosts(const std::vector<int8_t>& time_bin, const std::vector<int64_t>& step_end,
                      std::vector<int8_t>& halo_bin, std::vector<int64_t>& halo_end,
                      const ProcessGroup& processes);
  /// Bins that other processes' limiters want for this process's gas: (own index, bin) for
  /// each ghost entry of `wanted` (halo index, bin) sent to its owner; returns what arrived.
  std::vector<std::pair<uint32_t, int8_t>> to_owners(const std::vector<std::pair<uint32_t, int8_t>>& wanted,
                                                      const ProcessGroup& processes);

 private:
  size_t own_ = 0;
  Counts counts_;
  std::vector<std::vector<uint32_t>> sent_;   ///< per process, the own gas sent, in order
  std::vector<uint32_t> ghost_index_;         ///< each ghost's index on its owner
  std::vector<int32_t> ghost_owner_;
  std::vector<Vec3> ghost_pos_;     ///< the ghosts' positions and masses, which their tree reads
  std::vector<double> ghost_mass_;
};

template <class H>
std::vector<GasTargetBox> gas_target_boxes(const ParticleStore& p, const Octree& tree,
                                           const std::vector<uint32_t>& active_gas, int max_particles, double scale,
                                           H&& h) {
  const size_t ng = p.count(type_gas);
  std::vector<uint8_t> target(p.size(), 0);
  for (uint32_t i : active_gas) target[i] = 1;
  const auto& order = tree.order();
  std::vector<GasTargetBox> boxes;
  for (uint32_t g : tree.groups(max_particles)) {
    const OctreeNode& nd = tree.nodes()[g];
    GasTargetBox b{{HUGE_VAL, HUGE_VAL, HUGE_VAL}, {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL}, 0};
    bool any = false;
    for (uint32_t k = nd.begin; k < nd.end(); ++k) {
      const uint32_t i = order[k];
      if (i >= ng || !target[i]) continue;
      any = true;
      for (int d = 0; d < 3; ++d) {
        b.lo[d] = std::min(b.lo[d], p.pos[i][d]);
        b.hi[d] = std::max(b.hi[d], p.pos[i][d]);
      }
      b.radius = std::max(b.radius, scale * CubicSplineKernel::support * h(i));
    }
    if (any) boxes.push_back(b);
  }
  return boxes;
}

}  // namespace protogal
