// Octree over particles sorted along a Morton (Z-order) curve.
//
// One tree serves every walk: gravity (multipoles, softening extents), and later SPH
// neighbour searches and friends-of-friends (tight bounding boxes, particle ranges).
// Nodes are stored depth first, so a subtree is a contiguous index range and a walk
// needs no stack: from node i, descend to i + 1 or jump past the subtree to skip[i].
#pragma once
#include <cstdint>
#include <vector>

#include "particles.hpp"

namespace protogal {

struct OctreeNode {
  double center[3];   ///< geometric centre of the cube
  double half_side;   ///< half the cube side
  double lo[3], hi[3];///< tight bounding box of the node's particles
  double com[3];      ///< centre of mass
  double mass;
  double quad[6];     ///< traceless quadrupole about com: sum m (3 d_i d_j - d^2 delta_ij), order xx xy xz yy yz zz
  double max_softening;  ///< largest softening support radius of the node's particles
  uint32_t begin, end;   ///< particle range in tree order
  uint32_t skip;         ///< index of the first node after this subtree
  uint32_t leaf;         ///< 1 for a leaf (its particles are in [begin, end))
};

class Octree {
 public:
  /// Builds the tree. `softening_support[i]` is particle i's softening support radius
  /// (the distance beyond which its force is exactly Newtonian).
  void build(const std::vector<Vec3>& pos, const std::vector<double>& mass,
             const std::vector<double>& softening_support, int leaf_size = 8);

  /// Nodes holding at most `max_particles` particles whose parent holds more (or the root):
  /// the units of a grouped tree walk. Disjoint, and together they cover every particle.
  std::vector<uint32_t> groups(int max_particles) const;

  const std::vector<OctreeNode>& nodes() const { return nodes_; }
  /// Store index of the particle at tree position k.
  const std::vector<uint32_t>& order() const { return order_; }
  // Particle data in tree order (copies, for cache-friendly walks).
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }
  const std::vector<double>& z() const { return z_; }
  const std::vector<double>& m() const { return m_; }
  const std::vector<double>& softening() const { return h_; }
  size_t size() const { return order_.size(); }

 private:
  uint32_t build_node(uint32_t begin, uint32_t end, int level, const double center[3], double half);
  void compute_moments();

  std::vector<OctreeNode> nodes_;
  std::vector<uint32_t> order_;
  std::vector<uint64_t> keys_;
  std::vector<double> x_, y_, z_, m_, h_;
  int leaf_size_ = 8;
};

}  // namespace protogal
