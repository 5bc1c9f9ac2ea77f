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
#include <string>
#include <vector>

#include "frame.hpp"
#include "octree.hpp"
#include "params.hpp"
#include "particles.hpp"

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
};

/// What the tree walk reads at every node, in one cache line.
struct WalkNode {
  float com[3];
  float side2;  ///< (node side)^2
  float lo[3], hi[3];  ///< tight bounding box, rounded outward
  float mass;
  float max_softening, min_softening;
  uint32_t skip, count, leaf;
};

class Gravity {
 public:
  explicit Gravity(GravityParams params) : params_(std::move(params)) {}
  /// Softening support radius (2.8 eps) of every particle, from its softening class and the
  /// frame's softening.
  std::vector<double> softening_support(const ParticleStore& p, const Frame& frame) const;
  /// Checks that every particle type present has a positive softening.
  void check_softening(const ParticleStore& p) const;
  /// Builds `tree` over all particles at their current positions (the integrator owns it;
  /// the SPH walks use it too) and the compact node copy the walk reads.
  void build_tree(Octree& tree, const ParticleStore& p, const Frame& frame);
  /// Sets acc and pot of the listed particles from `tree`, as last built by build_tree.
  /// `use_old_acc` enables the relative criterion (it needs the previous accelerations).
  GravityStats compute(ParticleStore& p, const Octree& tree, const std::vector<uint32_t>& active, bool use_old_acc);
  const GravityParams& params() const { return params_; }

 private:
  GravityParams params_;
  std::vector<WalkNode> walk_;
  double build_seconds_ = 0;
};


}  // namespace protogal
