// The gas among which an SPH pass finds neighbours: the SPH particles of one tree, or on
// several processes those of the process's own tree and of a tree of the copies of the
// other processes' gas near it (the ghosts). The own gas then needs no second tree: its
// indices are its store indices, a ghost's are `ghost_base` plus its index in the ghosts'
// tree's store. Each candidate comes with its position (in a periodic box its image near
// the query) and its mass, so that a pass reads neighbours from the candidates rather than
// from a store; the trees keep no particle's support, so a pass that needs the
// candidates' supports 2h reads them from its smoothing lengths by index.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "octree.hpp"

namespace protogal {

/// A walk's candidates as columns (loops over them vectorise): positions (in a periodic box
/// at their images near the query), masses and indices, and room for their kernel supports
/// 2h, which the walk leaves for its caller to fill; the first `n` are in use, the columns
/// keep their room from walk to walk.
struct SphCandidates {
  std::vector<double> x, y, z, mass, support;
  std::vector<uint32_t> index;
  size_t n = 0;
  void push(uint32_t j, double px, double py, double pz, double m) {
    if (n == index.size()) {
      const size_t room = std::max<size_t>(256, 2 * n);
      for (auto* c : {&x, &y, &z, &mass, &support}) c->resize(room);
      index.resize(room);
    }
    x[n] = px;
    y[n] = py;
    z[n] = pz;
    mass[n] = m;
    index[n] = j;
    ++n;
  }
};

class SphNeighbours {
 public:
  /// One tree's SPH particles (implicit: every pass on one process is given its tree).
  SphNeighbours(const Octree& tree) : own_(tree) {}  // NOLINT(google-explicit-constructor)
  /// The own tree's and, when `ghosts` is given, the ghosts' tree's.
  SphNeighbours(const Octree& own, const Octree* ghosts, uint32_t ghost_base)
      : own_(own), ghosts_(ghosts), ghost_base_(ghost_base) {}

  /// f(j, x, y, z, m) for every SPH particle that may lie within `radius` of the box
  /// [lo, hi] (or, with `symmetric`, within its own support of it), as
  /// Octree::for_each_sph_near_box finds them: the own tree's first, then the ghosts'.
  template <class F>
  void near_box(const double lo[3], const double hi[3], double radius, bool symmetric, F&& f) const {
    visit(own_, 0, lo, hi, radius, symmetric, f);
    if (ghosts_) visit(*ghosts_, ghost_base_, lo, hi, radius, symmetric, f);
  }
  /// The candidates near_box finds, in place of those `out` held.
  void gather(const double lo[3], const double hi[3], double radius, bool symmetric, SphCandidates& out) const {
    out.n = 0;
    near_box(lo, hi, radius, symmetric,
             [&](uint32_t j, double x, double y, double z, double m) { out.push(j, x, y, z, m); });
  }
  /// f(j, r2, d, m) for every SPH particle with offset d = x_j - c (its nearest image in a
  /// periodic box) and |d|^2 = r2 < radius^2.
  template <class F>
  void in_ball(const double c[3], double radius, F&& f) const {
    const double r2max = radius * radius;
    near_box(c, c, radius, false, [&](uint32_t j, double x, double y, double z, double m) {
      const double d[3] = {x - c[0], y - c[1], z - c[2]};
      const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      if (r2 < r2max) f(j, r2, d, m);
    });
  }
  /// The tree the targets are grouped by (theirs).
  const Octree& own() const { return own_; }

 private:
  template <class F>
  static void visit(const Octree& tree, uint32_t base, const double lo[3], const double hi[3], double radius,
                    bool symmetric, F& f) {
    const uint32_t* order = tree.order().data();
    const double* m = tree.store_masses();
    tree.for_each_sph_near_box(lo, hi, radius, symmetric, [&](uint32_t k, double x, double y, double z) {
      f(base + order[k], x, y, z, m[order[k]]);
    });
  }

  const Octree& own_;
  const Octree* ghosts_ = nullptr;
  uint32_t ghost_base_ = 0;
};

}  // namespace protogal
