// Self-gravity: Barnes-Hut tree walk with quadrupole moments and cubic-spline softening
// (direct summation, the reference, is physics/gravity_direct.hpp).
//
// The walk is grouped: particles of one small tree node share one interaction list,
// built with the opening criterion measured from the group's bounding box (so every
// member sees at least the accuracy a lone particle at the box edge would), then each
// member sums its list in single precision with positions relative to the group centre.
// Nodes that pass the opening criterion but lie within a softening length are not opened:
// they act through softened multipoles (monopole and quadrupole of the spline potential,
// as GADGET-4 does), which matters when the softening spans much of the system (a
// cosmological sphere at high redshift, the dense centre of a galaxy).
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "frame.hpp"
#include "octree.hpp"
#include "params.hpp"
#include "particles.hpp"
#include "pm.hpp"
#include "processes.hpp"

namespace protogal {

enum class OpeningCriterion { barnes_hut, relative };

struct GravityParams {
  bool enabled = true;                  ///< false: no self-gravity (hydrodynamics tests)
  double G = 1;
  double theta = 0.5;                   ///< Barnes-Hut opening angle l/d
  OpeningCriterion opening = OpeningCriterion::barnes_hut;
  double force_tolerance = 0.005;       ///< relative criterion: alpha in G M l^2 / r^4 <= alpha |a_old|
  int group_size = 128;
  int leaf_size = 16;
  std::array<double, num_types> softening{};  ///< Plummer-equivalent, internal length units (comoving runs: comoving, before the cap)
  std::array<double, num_types> softening_max_physical{};  ///< comoving runs: cap on a * softening (0: none)
  // Periodic boxes (TreePM): the mesh, the split r_s in mesh cells and the tree's cut-off
  // radius in units of r_s (GADGET's PMGRID, ASMTH, RCUT).
  int pm_mesh = 64;
  double pm_split_cells = 1.5;
  double pm_cutoff = 4.5;

  static void declare(Parameters& p);
  static GravityParams from(const Parameters& p, double G);
  /// A static frame (a = 1) with these softening lengths: what a non-comoving run computes in.
  Frame static_frame() const {
    Frame f;
    f.softening = softening;
    return f;
  }
};

struct GravityStats {
  uint64_t node_interactions = 0;  ///< Newtonian and softened node terms
  uint64_t particle_interactions = 0;
  uint64_t active = 0;
  double build_seconds = 0;
  double walk_seconds = 0;
  uint64_t imported_particles = 0;  ///< several processes: particles of the others' trees this process walked
  uint64_t bytes_sent = 0;          ///< what this process sent: boxes of its groups, and parts of its tree
  /// CPU seconds (all threads) of the exchange's own work, which one process does not do:
  /// the top leaves and the top tree, the groups' boxes and the leaves they ask for, cutting
  /// out the parts of this tree the others import (the walks are interactions)
  double exchange_cpu_seconds = 0;
};

struct GravityTargets;

class Gravity {
 public:
  explicit Gravity(GravityParams params) : params_(std::move(params)) {}
  /// Softening support radius (2.8 eps) of every particle, from its softening class and the
  /// frame's softening.
  std::vector<double> softening_support(const ParticleStore& p, const Frame& frame) const;
  /// The same for each softening class (index: ParticleStore::softening_class).
  std::vector<double> class_supports(const Frame& frame) const;
  /// Checks that every particle type present has a positive softening.
  void check_softening(const ParticleStore& p) const;
  /// Builds `tree` over all particles at their current positions (the integrator owns it;
  /// the SPH walks use it too).
  void build_tree(Octree& tree, const ParticleStore& p, const Frame& frame);
  /// Sets acc and pot of the listed particles from `tree`, as last built by build_tree over
  /// these particles.
  /// `use_old_acc` enables the relative criterion (it needs the previous accelerations).
  GravityStats compute(ParticleStore& p, const Octree& tree, const std::vector<uint32_t>& active, bool use_old_acc);
  /// The same on R processes, each with its own particles and a tree over them in one cube
  /// (their cells are the one-process tree's), each process's particles a run of the cube's
  /// curve (issue 15). Every process holds the top tree: the cells above the processes'
  /// top leaves (cells of one process's tree that hold only its particles of their
  /// softening class, or its leaves that may share their cell), with their moments summed
  /// from the leaves'. A group walks it as the one tree; where it opens another process's
  /// leaf, it walks what that process sent of the subtree for boxes around the groups that
  /// open it (a locally essential tree, imported), and where it opens its own, its own
  /// tree. One list a group, summed once, so the bits depend on R but not on timing. The
  /// opening test and softening are those of one process. In a periodic box the walk is
  /// TreePM's short-range part, and the mesh takes every process's particles.
  GravityStats compute(ParticleStore& p, const Octree& tree, const std::vector<uint32_t>& active, bool use_old_acc,
                       const ProcessGroup& processes);
  const GravityParams& params() const { return params_; }
  /// A periodic box of side `box` (0: isolated, vacuum outside): from then on compute() is
  /// TreePM, the tree's pairs truncated at r_cut and found through the box's faces by the
  /// nearest image, the rest from the mesh (recomputed when all particles are active, held
  /// for the individual steps between).
  void set_periodic(double box);
  double periodic_box() const { return box_; }
  /// The held long-range part (periodic boxes), for checkpoints: a resumed run must hold
  /// the same until its next synchronisation point.
  const std::vector<Vec3>& long_range_acc() const { return long_acc_; }
  const std::vector<double>& long_range_pot() const { return long_pot_; }
  void restore_long_range(std::vector<Vec3> acc, std::vector<double> pot) {
    long_acc_ = std::move(acc);
    long_pot_ = std::move(pot);
  }
  /// Hands the held part over without a copy (while particles change process; empty where
  /// none is held); restore_long_range gives it back.
  void take_long_range(std::vector<Vec3>& acc, std::vector<double>& pot) {
    acc = std::exchange(long_acc_, {});
    pot = std::exchange(long_pot_, {});
  }
  /// After a compute() that renewed the long-range part: each particle's new minus held
  /// long-range acceleration, for the integrator's correction of the steps that used the
  /// held one; empty after other computations, or when the particles changed in between.
  const std::vector<Vec3>& long_range_change() const { return long_change_; }
  /// Frees the change once the integrator has applied it (24 bytes a particle).
  void release_long_range_change() { std::vector<Vec3>().swap(long_change_); }
  /// After a compute() on several processes: each active particle's interactions (its
  /// group's list on the top tree and the subtrees it opened; 0 for the others), the work
  /// the domains are balanced by.
  const std::vector<uint32_t>& cost() const { return cost_; }

 private:
  /// This process's active groups: their targets and geometry, which the walks read.
  GravityTargets groups_of(const ParticleStore& p, const Octree& tree, const std::vector<uint32_t>& active) const;
  /// Sets acc and pot of the groups' targets from the lists build(g, L) makes for each group
  /// (false: it had to open a node an import left out), and keeps each group's list length.
  /// The one loop of both walks (defined in gravity.cpp, the only place that calls it).
  template <class Build>
  GravityStats sum_groups(ParticleStore& p, const Octree& tree, GravityTargets& own, Build&& build) const;
  /// TreePM: the mesh's long-range part added to the active particles (of all processes).
  void add_long_range(ParticleStore& p, const std::vector<uint32_t>& active, const ProcessGroup& processes);

  GravityParams params_;
  double box_ = 0;
  std::optional<ParticleMesh> pm_;
  std::vector<Vec3> long_acc_;  ///< the mesh's part, from the last synchronisation point
  std::vector<double> long_pot_;
  std::vector<Vec3> long_change_;
  std::vector<uint32_t> cost_;
  double build_seconds_ = 0;
};


}  // namespace protogal
