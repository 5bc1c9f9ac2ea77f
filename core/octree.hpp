// Octree over particles sorted along a Morton (Z-order) curve.
//
// One tree serves every walk: gravity (multipoles, softening extents), SPH neighbour
// searches and friends-of-friends (bounding boxes, rounded outward to single precision;
// particle ranges).
// Nodes are stored depth first, so a subtree is a contiguous index range and a walk
// needs no stack: from node i, descend to i + 1 or jump past the subtree to skip[i].
// Particles with different softening supports (a few classes, e.g. gas and dark matter)
// sit in separate subtrees of the root, each over the whole cube.
#pragma once
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "filled_later.hpp"
#include "morton.hpp"
#include "particles.hpp"
#include "periodic.hpp"

namespace protogal {

/// float(v) moved one unit in the last place down (or up): below (above) v whatever the
/// rounding, for boxes that single precision must not shrink. The same as std::nextafter
/// toward -inf (+inf), inline: the tree build rounds every leaf's box.
inline float float_below(double v) {
  const float f = float(v);
  if (!(f > -std::numeric_limits<float>::infinity())) return f;  // -inf and NaN stay
  if (f == 0) return -std::numeric_limits<float>::denorm_min();
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  bits += f > 0 ? uint32_t(-1) : 1u;  // the magnitude down for positive f, up for negative
  float out;
  std::memcpy(&out, &bits, sizeof out);
  return out;
}
inline float float_above(double v) { return -float_below(-v); }

/// What the gravity walk reads at every node, in one cache line: the first of the node.
struct WalkNode {
  float com[3];        ///< centre of mass, rounded to single precision
  float side2;         ///< (cube side)^2
  float lo[3], hi[3];  ///< bounding box of the node's particles, rounded outward to single precision
  float mass;
  float max_softening, min_softening;  ///< largest and smallest softening support radius of its particles
  uint32_t skip;       ///< index of the first node after this subtree
  uint32_t count;      ///< number of particles
  uint8_t leaf;        ///< 1 for a leaf (its particles are in [begin, end()))
  uint8_t has_sph;     ///< whether it holds SPH (gas) particles
};
static_assert(sizeof(WalkNode) == 64, "one cache line");

/// A node: the walk's line, then what gravity reads of an accepted node and the SPH walks
/// read. What the walks compare in double precision is kept in double; what they read only
/// in single precision (the multipoles) or only to prune (the boxes) in single: 128 bytes,
/// where all double and a separate copy for the walk took 256.
struct alignas(64) OctreeNode {
  WalkNode walk;
  double com[3];         ///< centre of mass (the cube's centre for a massless node)
  double max_sph_support;///< largest SPH kernel support (2h) of the node's gas particles
  float quad[6];         ///< traceless quadrupole about com: sum m (3 d_i d_j - d^2 delta_ij), order xx xy xz yy yz zz
  float second_moment;   ///< sum m d^2 about com: the trace the quadrupole drops, needed inside the softening
  uint32_t begin;        ///< first particle, in tree order
  uint32_t end() const { return begin + walk.count; }
};
static_assert(sizeof(OctreeNode) == 128, "two cache lines a node");

/// Adds mass m at offset (dx, dy, dz) from a centre to the traceless quadrupole (xx xy xz yy
/// yz zz) and second moment about that centre: a particle's terms, or a child node's
/// parallel-axis terms (the tree's moments and the top tree of several processes').
inline void add_point_moments(double m, double dx, double dy, double dz, double quad[6], double& second) {
  const double r2 = dx * dx + dy * dy + dz * dz;
  second += m * r2;
  quad[0] += m * (3 * dx * dx - r2);
  quad[1] += m * (3 * dx * dy);
  quad[2] += m * (3 * dx * dz);
  quad[3] += m * (3 * dy * dy - r2);
  quad[4] += m * (3 * dy * dz);
  quad[5] += m * (3 * dz * dz - r2);
}

class Octree {
 public:
  /// Builds the tree. `softening_support[i]` is particle i's softening support radius
  /// (the distance beyond which its force is exactly Newtonian). The tree reads `pos` and
  /// `mass` where they are, through its order, and copies neither (32 bytes a particle):
  /// both must stay in place, unchanged, while the tree is used, and a change of either
  /// needs a new build.
  void build(const std::vector<Vec3>& pos, const std::vector<double>& mass,
             const std::vector<double>& softening_support, int leaf_size = 8);
  /// The same with particle i's support class_support[softening_class[i]], which needs no
  /// array of every particle's support: the tree reads `softening_class` where it is, as it
  /// reads the positions.
  void build(const std::vector<Vec3>& pos, const std::vector<double>& mass,
             const std::vector<uint8_t>& softening_class, const std::vector<double>& class_support, int leaf_size);
  /// Marks the first `n_sph` store particles (the gas) as SPH particles with kernel
  /// supports `sph_support[i]` (= 2h), and updates the node maxima. Call after build()
  /// and whenever smoothing lengths change; the topology is kept. Only the node maxima
  /// are kept (9 bytes a particle less): a walk that needs a neighbour's own support
  /// reads it where its caller keeps the smoothing lengths.
  void set_sph_support(const std::vector<double>& sph_support, size_t n_sph);
  /// After the store changed places (on several processes, where particles left and
  /// arrived): `new_index[i]` is old particle i's index among the `n` of the new store, or
  /// UINT32_MAX where it left. The next build starts its sort from the old order, with the
  /// arrivals sorted apart and merged in, as after a step, where it sorted every key afresh.
  void renumber(const std::vector<uint32_t>& new_index, size_t n);

  /// A periodic box of this side (0: isolated) for the SPH walks: neighbours are found
  /// through the faces and handed over at their images. Kept across rebuilds.
  void set_period(double box) { period_ = box; }
  /// Builds in this cube rather than the particles' own bounding cube (kept across
  /// rebuilds): a process's tree in the cube of all processes' particles has the cells,
  /// and away from the domain's edges the nodes, of the one tree over all of them.
  void set_root_cube(const double centre[3], double side) {
    for (int d = 0; d < 3; ++d) cube_centre_[d] = centre[d];
    cube_side_ = side;
  }
  /// The root cube around a bounding box [lo, hi]: its centre, and the largest extent a
  /// little enlarged so that the largest coordinate falls inside.
  static void bounding_cube(const double lo[3], const double hi[3], double centre[3], double& side);
  double period() const { return period_; }
  /// The most particles a leaf holds (the last build's).
  int leaf_size() const { return leaf_size_; }
  /// Whether a query within `reach` of the box [lo, hi] can meet a periodic image: only
  /// near the faces (or when particles lie outside the box); elsewhere the isolated walk,
  /// which is cheaper, finds the same neighbours.
  bool needs_images(const double lo[3], const double hi[3], double reach) const;
  /// How far for_each_sph_near_box looks: `radius`, or with `symmetric` at most the largest
  /// SPH support in the tree.
  double sph_reach(double radius, bool symmetric) const {
    return symmetric && !nodes_.empty() ? std::max(radius, nodes_[0].max_sph_support) : radius;
  }

  /// Calls f(k, r2, d) for every SPH particle (tree position k) with offset d = x_k - c
  /// (its nearest image in a periodic box) and |d|^2 = r2 < radius^2.
  template <class F>
  void for_each_sph_in_ball(const double c[3], double radius, F&& f) const;
  /// Calls f(k, x, y, z) for every SPH particle that may lie within `radius` of the box
  /// [lo, hi] (or, with `symmetric`, within its own support of it), with (x, y, z) its
  /// position, or in a periodic box each image that may: candidates for all the targets
  /// inside the box at once, so that one walk serves a whole group.
  template <class F>
  void for_each_sph_near_box(const double lo[3], const double hi[3], double radius, bool symmetric, F&& f) const;
  /// Whether the particle at tree position k is an SPH particle (set_sph_support).
  bool is_sph(uint32_t k) const { return order_[k] < n_sph_; }

  /// Nodes holding at most `max_particles` particles whose parent holds more (or the root):
  /// the units of a grouped tree walk. Disjoint, and together they cover every particle.
  std::vector<uint32_t> groups(int max_particles) const;

  /// Bits a dimension of the cells' keys: a cell of level L (the root cube 0) is the run of
  /// keys that agree above their last 3 (cell_bits - L) bits.
  static constexpr int cell_bits = 20;
  /// The key the last build sorted a position by, without its softening class: the Morton
  /// key of its finest cell in the root cube. (Several processes' trees in one cube share
  /// their cells, so their keys say which cells they share: physics/gravity's top tree.)
  uint64_t cell_key(const double x[3]) const { return cell_key_in(x, cube_lo_, key_scale_); }
  /// The same in the cube with lowest corner `lo` and `scale` finest cells a unit length.
  static uint64_t cell_key_in(const double x[3], const double lo[3], double scale) {
    uint64_t cell[3];
    for (int d = 0; d < 3; ++d) {
      const double s = (x[d] - lo[d]) * scale;
      cell[d] = std::min<uint64_t>((uint64_t(1) << cell_bits) - 1, static_cast<uint64_t>(std::max(0.0, s)));
    }
    return morton_key(cell);
  }
  /// The side of the last build's root cube.
  double root_side() const { return root_side_; }
  /// Whether the root's children are one subtree over the whole cube for each softening
  /// class (each a root of level 0), rather than the root being the cube's only node of level 0.
  bool split_by_class() const { return split_by_class_; }

  const FilledLater<OctreeNode>& nodes() const { return nodes_; }
  /// Store index of the particle at tree position k.
  const std::vector<uint32_t>& order() const { return order_; }
  /// Position (x, y, z) and mass of the particle at tree position k, read from the arrays
  /// the tree was built over.
  const double* position(uint32_t k) const { return pos_ + 3 * size_t(order_[k]); }
  double mass(uint32_t k) const { return mass_[order_[k]]; }
  /// Those arrays, in store order (packed x, y, z; masses), for walks that index them
  /// through order() themselves.
  const double* store_positions() const { return pos_; }
  const double* store_masses() const { return mass_; }
  /// Softening support radius of the particle at tree position k, in single precision: the
  /// gravity walk sums in it. From its class's, where the tree was built with classes.
  float softening(uint32_t k) const { return class_of_ ? class_h_[class_of_[order_[k]]] : h_[k]; }
  /// How softening(k) is found, for walks that read it themselves: the store's classes (or
  /// nullptr) and the classes' supports, else the supports in tree order.
  const uint8_t* store_softening_classes() const { return class_of_; }
  const float* class_softening() const { return class_h_.data(); }
  const float* softening_in_tree_order() const { return h_.data(); }
  size_t size() const { return order_.size(); }

 private:
  template <class Support>
  void build_with(const std::vector<Vec3>& pos, const std::vector<double>& mass, Support softening_support,
                  int leaf_size, const uint8_t* softening_class = nullptr, const std::vector<double>* class_support = nullptr);
  /// A sort entry of the build: a particle's key and store index, ordered by both.
  struct Keyed {
    uint64_t key;
    uint32_t index;
    bool operator<(const Keyed& o) const { return key < o.key || (key == o.key && index < o.index); }
  };
  /// What one thread builds: a subtree of at most a 32nd of a thread's share of the
  /// particles (or a leaf), or one of the top nodes above those (a top node of level -1 is
  /// the root over the softening classes). Listed depth first, as their nodes are stored.
  struct Piece {
    uint32_t begin, end;  ///< particles, in tree order
    int level;
    double center[3], half;
    bool top;
    uint32_t after = 0;  ///< a top node: the first piece after its subtree
    uint32_t first_node = 0, n_nodes = 0;
  };
  void plan_pieces(uint32_t begin, uint32_t end, int level, const double center[3], double half,
                   uint32_t piece_particles);
  /// Builds the subtree of [begin, end) from node `next` on, leaving `next` after its last node.
  void build_node(uint32_t begin, uint32_t end, int level, const double center[3], double half, uint32_t& next);
  /// Whether the cell of [begin, end) at `level` is a leaf, and the nodes below it and itself.
  bool is_leaf(uint32_t begin, uint32_t end, int level) const;
  size_t count_nodes(uint32_t begin, uint32_t end, int level) const;
  /// f(octant, start, stop) for each non-empty child cell of [begin, end) at `level`.
  template <class F>
  void for_each_octant(uint32_t begin, uint32_t end, int level, F&& f) const;
  void compute_moments();
  template <bool kPeriodic, class F>
  void sph_walk(const double lo[3], const double hi[3], double radius, bool symmetric, F& f) const;

  FilledLater<OctreeNode> nodes_;  ///< unset when made: the build's threads write every node
  std::vector<uint32_t> order_;
  size_t renumbered_tail_ = 0;  ///< the last entries of order_, arrivals since the build, in no order
  FilledLater<Keyed> keyed_;  ///< during a build: the sorted keys, written by the key loop's threads
  std::vector<Piece> pieces_;
  const double* pos_ = nullptr;   ///< the build's positions, packed x, y, z in store order
  const double* mass_ = nullptr;  ///< the build's masses, in store order
  std::vector<float> h_;  ///< softening in tree order, where the build had no classes
  const uint8_t* class_of_ = nullptr;  ///< the build's softening classes, in store order
  std::vector<float> class_h_;         ///< ... and their supports
  size_t n_sph_ = 0;  ///< the store's first n_sph_ particles are the SPH particles
  int leaf_size_ = 8;
  /// The build's loops run on the threads from this many particles on. Below it one thread
  /// is faster, which the many short steps of a small galaxy run feel. BM_TreeBuild on 1 and
  /// 2 threads: 0.25 against 0.32 ms at 8000, 0.38 either way at 10000, 0.50 against 0.45 ms
  /// at 12000; the CDM sphere of 4000 + 4000 to z = 4 on 2 threads: 6.16-6.27 s against
  /// 6.48-6.55 s with the threads from 5000 on (docs/scaling.md).
  static constexpr size_t kThreadedBuildParticles = 10000;
  bool threaded_ = true;  ///< of the last build, for the passes over its nodes after it
  double period_ = 0;
  double cube_centre_[3] = {0, 0, 0};
  double cube_side_ = 0;  ///< 0: the particles' bounding cube
  double cube_lo_[3] = {0, 0, 0};  ///< the last build's root cube: its lowest corner,
  double root_side_ = 0;           ///< side
  double key_scale_ = 0;           ///< and finest cells a unit length
  bool split_by_class_ = false;
  double root_lo_[3] = {0, 0, 0}, root_hi_[3] = {0, 0, 0};  ///< the particles' exact bounding box
};

inline bool Octree::needs_images(const double lo[3], const double hi[3], double reach) const {
  if (!(period_ > 0) || nodes_.empty()) return false;
  for (int d = 0; d < 3; ++d)
    if (!(root_lo_[d] >= 0 && root_hi_[d] < period_ && lo[d] - reach > 0 && hi[d] + reach < period_)) return true;
  return false;
}

template <class F>
void Octree::for_each_sph_near_box(const double lo[3], const double hi[3], double radius, bool symmetric, F&& f) const {
  if (needs_images(lo, hi, sph_reach(radius, symmetric)))
    sph_walk<true>(lo, hi, radius, symmetric, f);
  else
    sph_walk<false>(lo, hi, radius, symmetric, f);
}

template <bool kPeriodic, class F>
void Octree::sph_walk(const double lo[3], const double hi[3], double radius, bool symmetric, F& f) const {
  const double box = period_, inv_box = kPeriodic ? 1 / period_ : 0;
  // The nearest image of a separation (the rule of periodic.hpp, with the division taken out
  // of the walk's inner loops).
  auto nearest = [&](double d) { return d - box * std::nearbyint(d * inv_box); };
  double qc[3], qh[3];  // the query box's centre and half extent
  for (int d = 0; d < 3; ++d) {
    qc[d] = 0.5 * (lo[d] + hi[d]);
    qh[d] = 0.5 * (hi[d] - lo[d]);
  }
  const uint32_t nn = static_cast<uint32_t>(nodes_.size());
  for (uint32_t i = 0; i < nn;) {
    const OctreeNode& nd = nodes_[i];
    if (!nd.walk.has_sph) {
      i = nd.walk.skip;
      continue;
    }
    double gap2 = 0;
    for (int d = 0; d < 3; ++d) {
      // Periodic: the gap to the node's nearest image, the smallest over all images.
      const double nlo = nd.walk.lo[d], nhi = nd.walk.hi[d];
      const double g = kPeriodic ? std::max(0.0, std::fabs(nearest(0.5 * (nlo + nhi) - qc[d])) - 0.5 * (nhi - nlo) - qh[d])
                                 : std::max({0.0, nlo - hi[d], lo[d] - nhi});
      gap2 += g * g;
    }
    const double reach = symmetric ? std::max(radius, nd.max_sph_support) : radius;
    if (gap2 >= reach * reach) {
      i = nd.walk.skip;
    } else if (nd.walk.leaf) {
      for (uint32_t k = nd.begin; k < nd.end(); ++k) {
        if (!is_sph(k)) continue;
        const double* x = position(k);
        if constexpr (!kPeriodic) {
          f(k, x[0], x[1], x[2]);
          continue;
        }
        double near[3];  // the image nearest the query's centre
        int extra[3];    // 1 where the images on both sides may also be in reach (a query near half the box)
        for (int d = 0; d < 3; ++d) {
          near[d] = x[d] - box * std::nearbyint((x[d] - qc[d]) * inv_box);
          extra[d] = qh[d] + reach > 0.5 * box;
        }
        if (!(extra[0] | extra[1] | extra[2])) {
          f(k, near[0], near[1], near[2]);
          continue;
        }
        for (int sx = -extra[0]; sx <= extra[0]; ++sx)
          for (int sy = -extra[1]; sy <= extra[1]; ++sy)
            for (int sz = -extra[2]; sz <= extra[2]; ++sz) {
              const double im[3] = {near[0] + sx * box, near[1] + sy * box, near[2] + sz * box};
              double g2 = 0;
              for (int d = 0; d < 3; ++d) {
                const double g = std::max(0.0, std::fabs(im[d] - qc[d]) - qh[d]);
                g2 += g * g;
              }
              if (g2 < reach * reach) f(k, im[0], im[1], im[2]);
            }
      }
      i = nd.walk.skip;
    } else {
      ++i;
    }
  }
}

template <class F>
void Octree::for_each_sph_in_ball(const double c[3], double radius, F&& f) const {
  const double r2max = radius * radius;
  for_each_sph_near_box(c, c, radius, false, [&](uint32_t k, double x, double y, double z) {
    const double d[3] = {x - c[0], y - c[1], z - c[2]};
    const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (r2 < r2max) f(k, r2, d);
  });
}

}  // namespace protogal
