#include "octree.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "clock.hpp"
#include "morton.hpp"

namespace protogal {

namespace {

constexpr int kMortonBits = Octree::cell_bits;  // per dimension: 60-bit keys, the softening class above them
constexpr size_t kMaxSofteningClasses = 8;  // in 3 bits; more distinct supports than this: one tree, no split

/// Insertion sort of v[0, n) that gives up (returning false, the range partly sorted) after
/// `max_moves` element moves: linear on an almost sorted list, bounded otherwise.
template <class T>
bool insertion_sort_within(T* v, size_t n, size_t max_moves) {
  size_t moves = 0;
  for (size_t k = 1; k < n; ++k) {
    if (!(v[k] < v[k - 1])) continue;
    const auto item = v[k];
    size_t m = k;
    for (; m > 0 && item < v[m - 1]; --m) v[m] = v[m - 1];
    v[m] = item;
    moves += k - m;
    if (moves > max_moves) return false;
  }
  return true;
}

/// The centre of child cell `octant` (bits x, y, z from the highest) of a cell of half side `half`.
void child_center(const double center[3], double half, uint32_t octant, double out[3]) {
  for (int d = 0; d < 3; ++d) out[d] = center[d] + (((octant >> (2 - d)) & 1) ? 0.5 : -0.5) * half;
}

/// A node's fields that the build sets (compute_moments sets the others), but its skip.
void start_node(OctreeNode& nd, uint32_t begin, uint32_t end, const double center[3], double half, bool leaf) {
  for (int d = 0; d < 3; ++d) nd.com[d] = center[d];  // the cube's centre, until compute_moments puts the centre of mass there
  nd.walk.side2 = float(4 * half * half);
  nd.begin = begin;
  nd.walk.count = end - begin;
  nd.walk.leaf = leaf ? 1 : 0;
}

}  // namespace

void Octree::bounding_cube(const double lo[3], const double hi[3], double centre[3], double& side) {
  side = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-300}) * (1.0 + 1e-9);
  for (int d = 0; d < 3; ++d) centre[d] = 0.5 * (lo[d] + hi[d]);
}

void Octree::build(const std::vector<Vec3>& pos, const std::vector<double>& mass,
                   const std::vector<double>& softening_support, int leaf_size) {
  build_with(pos, mass, [&](size_t i) { return softening_support[i]; }, leaf_size);
}

void Octree::build(const std::vector<Vec3>& pos, const std::vector<double>& mass,
                   const std::vector<uint8_t>& softening_class, const std::vector<double>& class_support,
                   int leaf_size) {
  build_with(pos, mass, [&](size_t i) { return class_support[softening_class[i]]; }, leaf_size,
             softening_class.data(), &class_support);
}

template <class Support>
void Octree::build_with(const std::vector<Vec3>& pos, const std::vector<double>& mass, Support softening_support,
                        int leaf_size, const uint8_t* softening_class, const std::vector<double>* class_support) {
  const size_t n = pos.size();
  if (n == 0) throw std::invalid_argument("Octree::build: no particles");
  if (n >= UINT32_MAX) throw std::invalid_argument("Octree::build: too many particles");
  leaf_size_ = std::max(1, leaf_size);
  threaded_ = n >= kThreadedBuildParticles;

  double c[3], side = cube_side_;
  if (cube_side_ > 0) {
    for (int d = 0; d < 3; ++d) c[d] = cube_centre_[d];
  } else {
    Vec3 lo = pos[0], hi = pos[0];
    for (const auto& p : pos) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    bounding_cube(lo.data(), hi.data(), c, side);
  }
  const double root_lo[3] = {c[0] - 0.5 * side, c[1] - 0.5 * side, c[2] - 0.5 * side};
  const double scale = double(1u << kMortonBits) / side;  // locals: the key loop's stores may not alias them
  for (int d = 0; d < 3; ++d) cube_lo_[d] = root_lo[d];
  root_side_ = side;
  key_scale_ = scale;

  // Particles of different softening supports (gas and dark matter in a cosmological run)
  // go to separate subtrees below the root: every other node then holds one support, so a
  // node inside the softening can act through softened multipoles instead of being opened.
  std::vector<double> supports;
  for (size_t i = 0; i < n; ++i)
    if (const double h = softening_support(i); std::find(supports.begin(), supports.end(), h) == supports.end()) {
      supports.push_back(h);
      if (supports.size() > kMaxSofteningClasses) break;
    }
  if (supports.size() > kMaxSofteningClasses) supports.assign(1, 0.0);  // adaptive softening: no split
  std::sort(supports.begin(), supports.end());
  auto class_of = [&](size_t i) -> uint32_t {
    if (supports.size() == 1) return 0;
    return static_cast<uint32_t>(std::lower_bound(supports.begin(), supports.end(), softening_support(i)) -
                                 supports.begin());
  };

  // Keys listed in the previous tree's order when there is one: between the steps of a
  // run the particles barely move, so that list is almost sorted already.
  const bool rebuild = order_.size() == n;
  FilledLater<Keyed>& keyed = keyed_;
  keyed.resize(n);
#pragma omp parallel for schedule(static) if (threaded_)
  for (size_t k = 0; k < n; ++k) {
    const uint32_t i = rebuild ? order_[k] : static_cast<uint32_t>(k);
    keyed[k] = {uint64_t(class_of(i)) << (3 * kMortonBits) | cell_key_in(pos[i].data(), root_lo, scale), i};
  }
  // Ties broken by index: the same input always gives the same tree, whichever sort runs.
  // After renumber() the arrivals at the end are sorted apart and merged in (with a buffer
  // the size of the arrivals).
  const size_t tail = rebuild ? std::min(renumbered_tail_, n) : 0;
  if (!rebuild || !insertion_sort_within(keyed.data(), n - tail, 4 * n)) {
    std::sort(keyed.begin(), keyed.end());
  } else if (tail > 0) {
    std::sort(keyed.end() - tail, keyed.end());
    std::inplace_merge(keyed.begin(), keyed.end() - tail, keyed.end());
  }
  renumbered_tail_ = 0;
  auto class_at = [&](size_t k) { return keyed[k].key >> (3 * kMortonBits); };

  order_.resize(n);
  pos_ = packed_doubles(pos);
  mass_ = mass.data();
  class_of_ = softening_class;
  class_h_.clear();
  if (class_support)
    for (double s : *class_support) class_h_.push_back(float(s));
  if (class_of_) std::vector<float>().swap(h_);  // read through the classes: 4 bytes a particle less
  else h_.resize(n);
  {
    uint32_t* order = order_.data();
    float* h = class_of_ ? nullptr : h_.data();
#pragma omp parallel for schedule(static) if (threaded_)
    for (size_t k = 0; k < n; ++k) {
      const uint32_t i = keyed[k].index;
      order[k] = i;
      if (h) h[k] = float(softening_support(i));
    }
  }
  n_sph_ = 0;

  // The threads build pieces of at most a 32nd of a thread's share of the particles, below
  // top nodes that one thread makes; every node's place is known before any is built, so the
  // tree is the same for any number of threads (the pieces only share out the work).
  const double center[3] = {c[0], c[1], c[2]};
  const uint32_t piece_particles = std::max<uint32_t>(uint32_t(leaf_size_), uint32_t(n / (32 * size_t(thread_count()))));
  pieces_.clear();
  split_by_class_ = class_at(0) != class_at(n - 1);
  if (!split_by_class_) {
    plan_pieces(0, static_cast<uint32_t>(n), 0, center, 0.5 * side, piece_particles);
  } else {
    // A root over the whole cube whose children are one full-cube subtree per class.
    pieces_.push_back({0, static_cast<uint32_t>(n), -1, {c[0], c[1], c[2]}, 0.5 * side, true});
    for (uint32_t start = 0; start < n;) {
      uint32_t stop = start;
      while (stop < n && class_at(stop) == class_at(start)) ++stop;
      plan_pieces(start, stop, 0, center, 0.5 * side, piece_particles);
      start = stop;
    }
    pieces_[0].after = static_cast<uint32_t>(pieces_.size());
  }
  // The nodes counted first: a vector left to grow would hold the old and the new copy at
  // once, in the largest array of the tree.
#pragma omp parallel for schedule(dynamic, 4) if (threaded_)
  for (size_t q = 0; q < pieces_.size(); ++q) {
    Piece& pc = pieces_[q];
    pc.n_nodes = pc.top ? 1 : static_cast<uint32_t>(count_nodes(pc.begin, pc.end, pc.level));
  }
  size_t n_nodes = 0;
  for (Piece& pc : pieces_) {
    pc.first_node = static_cast<uint32_t>(n_nodes);
    n_nodes += pc.n_nodes;
  }
  nodes_.clear();
  if (nodes_.capacity() > n_nodes + n_nodes / 4) FilledLater<OctreeNode>().swap(nodes_);
  // Room for an eighth more: the count grows a little from one build to the next as the
  // particles cluster, and each time it outgrew the room every node was copied into new
  // pages. Room never written takes no memory (glibc maps arrays this large on their own).
  if (n_nodes > nodes_.capacity()) nodes_.reserve(n_nodes + n_nodes / 8);
  nodes_.resize(n_nodes);
#pragma omp parallel for schedule(dynamic, 4) if (threaded_)
  for (size_t q = 0; q < pieces_.size(); ++q) {
    const Piece& pc = pieces_[q];
    uint32_t next = pc.first_node;
    if (!pc.top) {
      build_node(pc.begin, pc.end, pc.level, pc.center, pc.half, next);
      continue;
    }
    OctreeNode& nd = nodes_[next];
    start_node(nd, pc.begin, pc.end, pc.center, pc.half, false);
    nd.walk.skip = pc.after < pieces_.size() ? pieces_[pc.after].first_node : static_cast<uint32_t>(n_nodes);
  }
  FilledLater<Keyed>().swap(keyed_);  // only the build reads them; 16 bytes a particle
  compute_moments();
}

void Octree::plan_pieces(uint32_t begin, uint32_t end, int level, const double center[3], double half,
                         uint32_t piece_particles) {
  const bool top = !is_leaf(begin, end, level) && end - begin > piece_particles;
  const size_t me = pieces_.size();
  pieces_.push_back({begin, end, level, {center[0], center[1], center[2]}, half, top});
  if (!top) return;
  for_each_octant(begin, end, level, [&](uint32_t octant, uint32_t start, uint32_t stop) {
    double cc[3];
    child_center(center, half, octant, cc);
    plan_pieces(start, stop, level + 1, cc, 0.5 * half, piece_particles);
  });
  pieces_[me].after = static_cast<uint32_t>(pieces_.size());
}

bool Octree::is_leaf(uint32_t begin, uint32_t end, int level) const {
  return end - begin <= static_cast<uint32_t>(leaf_size_) || level >= kMortonBits;
}

template <class F>
void Octree::for_each_octant(uint32_t begin, uint32_t end, int level, F&& f) const {
  const int shift = 3 * (kMortonBits - 1 - level);
  uint32_t start = begin;
  for (uint32_t octant = 0; octant < 8 && start < end; ++octant) {
    // Keys are sorted, so the particles of each octant are one contiguous run.
    const uint32_t stop = static_cast<uint32_t>(
        std::partition_point(keyed_.begin() + start, keyed_.begin() + end,
                             [&](const Keyed& k) { return ((k.key >> shift) & 7u) <= octant; }) -
        keyed_.begin());
    if (stop > start) f(octant, start, stop);
    start = stop;
  }
}

size_t Octree::count_nodes(uint32_t begin, uint32_t end, int level) const {
  size_t count = 1;
  if (!is_leaf(begin, end, level))
    for_each_octant(begin, end, level, [&](uint32_t, uint32_t start, uint32_t stop) {
      count += count_nodes(start, stop, level + 1);
    });
  return count;
}

void Octree::build_node(uint32_t begin, uint32_t end, int level, const double center[3], double half, uint32_t& next) {
  const uint32_t idx = next++;
  start_node(nodes_[idx], begin, end, center, half, is_leaf(begin, end, level));
  if (!nodes_[idx].walk.leaf)
    for_each_octant(begin, end, level, [&](uint32_t octant, uint32_t start, uint32_t stop) {
      double cc[3];
      child_center(center, half, octant, cc);
      build_node(start, stop, level + 1, cc, 0.5 * half, next);
    });
  nodes_[idx].walk.skip = next;
}

void Octree::compute_moments() {
  // Summed in double precision and stored in single. A node's double sums are needed until
  // its parent is summed: children follow their parent in depth-first order, so in a
  // reverse sweep a parent's children are the last nodes finished (the latest on the stack
  // is the first child), and a stack of finished nodes holds what the parents read.
  // Each thread sweeps whole pieces; the top nodes come last, with the pieces' sums pushed
  // as the one sweep over all nodes would have left them, so the sums are the same.
  struct Sums {
    double mass, quad[6], second_moment;
  };
  struct Box {
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  };
  // Inlined in both sweeps: called, it made the moments of BM_TreeBuild/100000 on one thread
  // 1.55 ms against 1.31 for the one sweep before.
  auto finish = [this](size_t ii, std::vector<Sums>& finished, Box& particles) __attribute__((always_inline)) {
    OctreeNode& nd = nodes_[ii];
    WalkNode& w = nd.walk;
    Sums s{};
    size_t n_children = 0;
    double cx = 0, cy = 0, cz = 0;
    float hmax = 0, hmin = HUGE_VALF;
    if (w.leaf) {
      double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
      for (uint32_t k = nd.begin; k < nd.end(); ++k) {
        const double m = mass(k), *p = position(k);
        s.mass += m;
        cx += m * p[0]; cy += m * p[1]; cz += m * p[2];
        hmax = std::max(hmax, softening(k));
        hmin = std::min(hmin, softening(k));
        for (int d = 0; d < 3; ++d) { lo[d] = std::min(lo[d], p[d]); hi[d] = std::max(hi[d], p[d]); }
      }
      // Rounding is monotonic, so a parent's minimum of its children's rounded extremes is
      // the rounding of its own exact extreme.
      for (int d = 0; d < 3; ++d) {
        w.lo[d] = float_below(lo[d]);
        w.hi[d] = float_above(hi[d]);
        particles.lo[d] = std::min(particles.lo[d], lo[d]);
        particles.hi[d] = std::max(particles.hi[d], hi[d]);
      }
    } else {
      for (int d = 0; d < 3; ++d) { w.lo[d] = HUGE_VALF; w.hi[d] = -HUGE_VALF; }
      for (uint32_t c = ii + 1; c < w.skip; c = nodes_[c].walk.skip) {
        const OctreeNode& ch = nodes_[c];
        const double m = finished[finished.size() - 1 - n_children++].mass;
        s.mass += m;
        cx += m * ch.com[0]; cy += m * ch.com[1]; cz += m * ch.com[2];
        hmax = std::max(hmax, ch.walk.max_softening);
        hmin = std::min(hmin, ch.walk.min_softening);
        for (int d = 0; d < 3; ++d) { w.lo[d] = std::min(w.lo[d], ch.walk.lo[d]); w.hi[d] = std::max(w.hi[d], ch.walk.hi[d]); }
      }
    }
    if (s.mass > 0) { cx /= s.mass; cy /= s.mass; cz /= s.mass; }
    else { cx = nd.com[0]; cy = nd.com[1]; cz = nd.com[2]; }  // massless: the cube's centre
    nd.com[0] = cx; nd.com[1] = cy; nd.com[2] = cz;
    for (int d = 0; d < 3; ++d) w.com[d] = float(nd.com[d]);
    w.max_softening = hmax;
    w.min_softening = hmin;
    nd.max_sph_support = 0;
    w.has_sph = 0;
    auto add_point = [&](double weight, double dx, double dy, double dz) {
      add_point_moments(weight, dx, dy, dz, s.quad, s.second_moment);
    };
    if (w.leaf) {
      for (uint32_t k = nd.begin; k < nd.end(); ++k) {
        const double* p = position(k);
        add_point(mass(k), p[0] - cx, p[1] - cy, p[2] - cz);
      }
    } else {
      // Parallel-axis theorem: each child's own quadrupole plus its mass at its centre.
      size_t j = 0;
      for (uint32_t c = ii + 1; c < w.skip; c = nodes_[c].walk.skip) {
        const Sums& ch = finished[finished.size() - 1 - j++];
        for (int k = 0; k < 6; ++k) s.quad[k] += ch.quad[k];
        s.second_moment += ch.second_moment;
        add_point(ch.mass, nodes_[c].com[0] - cx, nodes_[c].com[1] - cy, nodes_[c].com[2] - cz);
      }
    }
    w.mass = float(s.mass);
    for (int k = 0; k < 6; ++k) nd.quad[k] = float(s.quad[k]);
    nd.second_moment = float(s.second_moment);
    finished.resize(finished.size() - n_children);
    finished.push_back(s);
  };
  std::vector<Sums> piece_sums(pieces_.size());
  std::vector<Box> piece_boxes(pieces_.size());
#pragma omp parallel if (threaded_)
  {
    std::vector<Sums> finished;
#pragma omp for schedule(dynamic, 4)
    for (size_t q = 0; q < pieces_.size(); ++q) {
      const Piece& pc = pieces_[q];
      if (pc.top) continue;
      finished.clear();
      Box particles;  // the thread's own until the end (neighbouring pieces' boxes share cache lines)
      for (size_t ii = pc.first_node + pc.n_nodes; ii-- > pc.first_node;) finish(ii, finished, particles);
      piece_sums[q] = finished.back();
      piece_boxes[q] = particles;
    }
  }
  std::vector<Sums> finished;
  Box all;
  for (size_t q = pieces_.size(); q-- > 0;) {
    if (pieces_[q].top) {
      finish(pieces_[q].first_node, finished, all);
      continue;
    }
    finished.push_back(piece_sums[q]);
    for (int d = 0; d < 3; ++d) {
      all.lo[d] = std::min(all.lo[d], piece_boxes[q].lo[d]);
      all.hi[d] = std::max(all.hi[d], piece_boxes[q].hi[d]);
    }
  }
  for (int d = 0; d < 3; ++d) { root_lo_[d] = all.lo[d]; root_hi_[d] = all.hi[d]; }
}

void Octree::set_sph_support(const std::vector<double>& support, size_t n_sph) {
  n_sph_ = n_sph;
  // Children before parents: the pieces' nodes by their threads, then the top nodes.
  auto finish = [this, &support, n_sph](size_t ii) {
    OctreeNode& nd = nodes_[ii];
    WalkNode& w = nd.walk;
    double hmax = 0;
    uint8_t any = 0;
    if (w.leaf) {
      for (uint32_t k = nd.begin; k < nd.end(); ++k) {
        const uint32_t i = order_[k];
        if (i >= n_sph) continue;
        any = 1;
        hmax = std::max(hmax, support[i]);
      }
    } else {
      for (uint32_t c = ii + 1; c < w.skip; c = nodes_[c].walk.skip) {
        any |= nodes_[c].walk.has_sph;
        hmax = std::max(hmax, nodes_[c].max_sph_support);
      }
    }
    nd.walk.has_sph = any;
    nd.max_sph_support = hmax;
  };
#pragma omp parallel for schedule(dynamic, 4) if (threaded_)
  for (size_t q = 0; q < pieces_.size(); ++q)
    if (!pieces_[q].top)
      for (size_t ii = pieces_[q].first_node + pieces_[q].n_nodes; ii-- > pieces_[q].first_node;) finish(ii);
  for (size_t q = pieces_.size(); q-- > 0;)
    if (pieces_[q].top) finish(pieces_[q].first_node);
}

void Octree::renumber(const std::vector<uint32_t>& new_index, size_t n) {
  if (new_index.size() != order_.size()) {  // not this tree's store: the next build sorts afresh
    order_.clear();
    return;
  }
  std::vector<uint8_t> kept(n, 0);
  const size_t sorted = order_.size() - std::min(renumbered_tail_, order_.size());
  size_t w = 0, sorted_kept = 0;
  for (size_t k = 0; k < order_.size(); ++k) {
    const uint32_t j = new_index[order_[k]];
    if (j == UINT32_MAX) continue;
    if (j >= n || kept[j]) {  // not a renumbering: the next build sorts afresh
      order_.clear();
      return;
    }
    order_[w++] = j;
    kept[j] = 1;
    sorted_kept += k < sorted;
  }
  order_.resize(n);
  for (uint32_t j = 0; j < n; ++j)
    if (!kept[j]) order_[w++] = j;
  renumbered_tail_ = n - sorted_kept;
}

std::vector<uint32_t> Octree::groups(int max_particles) const {
  std::vector<uint32_t> out;
  for (uint32_t i = 0; i < nodes_.size();) {
    const OctreeNode& nd = nodes_[i];
    if (nd.walk.leaf || nd.walk.count <= static_cast<uint32_t>(max_particles)) {
      out.push_back(i);
      i = nd.walk.skip;
    } else {
      ++i;
    }
  }
  return out;
}

}  // namespace protogal
