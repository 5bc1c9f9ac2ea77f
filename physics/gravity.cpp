#include "gravity.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <tuple>
#include <numeric>

#include "clock.hpp"
#include "error.hpp"
#include "log.hpp"
#include "periodic.hpp"
#include "softening.hpp"

namespace protogal {

void GravityParams::declare(Parameters& p) {
  p.declare({.section = "Gravity", .key = "enabled", .type = ParamType::boolean, .default_value = "true",
             .doc = "self-gravity on; false for pure hydrodynamics tests (the tree is still built for SPH)"});
  p.declare({.section = "Gravity", .key = "theta", .type = ParamType::real, .default_value = "0.5",
             .doc = "Barnes-Hut opening angle l/d, d measured from the walk group's bounding box "
                    "(the paper's runs used 1.0)",
             .min = 0.01, .max = 1.5});
  p.declare({.section = "Gravity", .key = "opening", .type = ParamType::string, .default_value = "bh",
             .doc = "opening criterion: bh (geometric, theta) or relative (GADGET's, ErrTolForceAcc)",
             .choices = {"bh", "relative"}});
  p.declare({.section = "Gravity", .key = "ErrTolForceAcc", .type = ParamType::real, .default_value = "0.005",
             .doc = "relative criterion: accept a node if G M l^2 / d^4 <= ErrTolForceAcc |a_old|",
             .min = 1e-8, .max = 1.0});
  p.declare({.section = "Gravity", .key = "group_size", .type = ParamType::integer, .default_value = "128",
             .doc = "particles per walk group (they share one interaction list)", .min = 1.0, .max = 4096.0});
  p.declare({.section = "Gravity", .key = "pm_mesh", .type = ParamType::integer, .default_value = "64",
             .doc = "periodic boxes (TreePM): cells per side of the particle mesh of the long-range force (even)",
             .min = 4.0, .max = 4096.0});
  p.declare({.section = "Gravity", .key = "pm_split", .type = ParamType::real, .default_value = "1.5",
             .doc = "periodic boxes: the force split r_s in mesh cells (GADGET's ASMTH); 1.5 with the TSC mesh keeps "
                    "the p99 force error below 5e-3 (docs/physics.md#treepm)",
             .min = 0.5, .max = 10.0});
  p.declare({.section = "Gravity", .key = "pm_cutoff", .type = ParamType::real, .default_value = "4.5",
             .doc = "periodic boxes: the tree's pairs end at this many r_s, where erfc(r / 2 r_s) < 1.5e-3 "
                    "(GADGET's RCUT)",
             .min = 2.0, .max = 10.0});
  p.declare({.section = "Gravity", .key = "leaf_size", .type = ParamType::integer, .default_value = "16",
             .doc = "maximum particles in a tree leaf (32: 14 bytes a particle less memory, about 3% more time on "
                    "a CDM sphere of 10^6)",
             .min = 1.0, .max = 1024.0});
  for (int t = 0; t < num_types; ++t)
    p.declare({.section = "Gravity", .key = "softening_type" + std::to_string(t), .type = ParamType::real,
               .default_value = "0", .unit = "internal length",
               .doc = "Plummer-equivalent softening of particle type " + std::to_string(t) +
                      " (spline support 2.8x this); must be > 0 for every type present",
               .min = 0.0});
  for (int t = 0; t < num_types; ++t)
    p.declare({.section = "Gravity", .key = "softening_max_physical_type" + std::to_string(t), .type = ParamType::real,
               .default_value = "0", .unit = "internal length (physical)",
               .doc = "comoving runs: the softening of type " + std::to_string(t) +
                      " is min(softening_type" + std::to_string(t) + ", this / a), as GADGET's SofteningMaxPhys "
                      "(0: fixed in comoving units)",
               .min = 0.0});
}

GravityParams GravityParams::from(const Parameters& p, double G) {
  GravityParams g;
  g.enabled = p.boolean("Gravity", "enabled");
  g.G = G;
  g.theta = p.real("Gravity", "theta");
  g.opening = p.string("Gravity", "opening") == "relative" ? OpeningCriterion::relative
                                                            : OpeningCriterion::barnes_hut;
  g.force_tolerance = p.real("Gravity", "ErrTolForceAcc");
  g.group_size = static_cast<int>(p.integer("Gravity", "group_size"));
  g.leaf_size = static_cast<int>(p.integer("Gravity", "leaf_size"));
  g.pm_mesh = static_cast<int>(p.integer("Gravity", "pm_mesh"));
  g.pm_split_cells = p.real("Gravity", "pm_split");
  g.pm_cutoff = p.real("Gravity", "pm_cutoff");
  for (int t = 0; t < num_types; ++t) {
    g.softening[t] = p.real("Gravity", "softening_type" + std::to_string(t));
    g.softening_max_physical[t] = p.real("Gravity", "softening_max_physical_type" + std::to_string(t));
  }
  return g;
}

std::vector<double> Gravity::class_supports(const Frame& frame) const {
  std::vector<double> h(frame.softening.size());
  for (size_t c = 0; c < h.size(); ++c) h[c] = kSplineSupportPerPlummer * frame.softening[c];
  return h;
}

std::vector<double> Gravity::softening_support(const ParticleStore& p, const Frame& frame) const {
  const std::vector<double> of_class = class_supports(frame);
  std::vector<double> h(p.size());
  for (size_t i = 0; i < p.size(); ++i) h[i] = of_class[p.softening_class[i]];
  return h;
}

void Gravity::check_softening(const ParticleStore& p) const {
  if (!params_.enabled) return;
  const auto counts = p.counts();
  for (int t = 0; t < num_types; ++t)
    if (counts[t] > 0 && !(params_.softening[t] > 0))
      throw InputError("Gravity:softening_type" + std::to_string(t) + " must be > 0: the initial conditions hold " +
                       std::to_string(counts[t]) + " particles of type " + std::to_string(t));
}

void Gravity::set_periodic(double box) {
  box_ = box;
  pm_.reset();
  if (!(box > 0)) return;
  // The tree's short-range force takes each pair at its nearest image only, so it must
  // vanish within half a box: beyond, the other images' short-range forces would be lost.
  const double cutoff_cells = params_.pm_cutoff * params_.pm_split_cells;
  if (cutoff_cells >= 0.5 * params_.pm_mesh) {
    int smallest = int(std::floor(2 * cutoff_cells)) + 1;  // the smallest even mesh above 2 cutoff_cells
    smallest += smallest % 2;
    throw InputError(log::format("Gravity:pm_mesh = %d with Gravity:pm_split = %g and Gravity:pm_cutoff = %g puts "
                                 "the tree's cut-off at %.3g of the box, beyond the half box its nearest images "
                                 "reach: take Gravity:pm_mesh >= %d, or a smaller pm_split or pm_cutoff",
                                 params_.pm_mesh, params_.pm_split_cells, params_.pm_cutoff,
                                 cutoff_cells / params_.pm_mesh, smallest));
  }
  pm_.emplace(params_.pm_mesh, box, params_.G, params_.pm_split_cells * box / params_.pm_mesh);
}

void Gravity::build_tree(Octree& tree, const ParticleStore& p, const Frame& frame) {
  const auto t0 = std::chrono::steady_clock::now();
  tree.build(p.pos, p.mass, p.softening_class, class_supports(frame), params_.leaf_size);
  tree.set_period(box_);  // the SPH walks on this tree go through the same faces
  build_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

namespace {

/// Parallel float columns sharing one count, so that appending needs one capacity check.
template <int K>
struct Columns {
  std::array<std::vector<float>, K> col;
  size_t n = 0;
  void clear() { n = 0; }
  /// Makes room for one more row and returns its index.
  size_t push() {
    if (n == col[0].size())
      for (auto& c : col) c.resize(std::max<size_t>(256, 2 * c.size()));
    return n++;
  }
  float* operator[](int k) { return col[k].data(); }
  const float* operator[](int k) const { return col[k].data(); }
};

/// Interaction lists of one walk group, in single precision relative to the group centre.
struct Lists {
  Columns<10> nodes;  ///< accepted nodes: x, y, z, mass, traceless quadrupole (xx xy xz yy yz zz)
  Columns<11> trunc;  ///< periodic boxes: accepted nodes as `nodes`, then the second moment
  Columns<12> soft;   ///< accepted nodes within a softening length: as `nodes`, then second moment, support
  Columns<4> far;     ///< particles certainly outside every softening support: x, y, z, mass
  Columns<5> near;    ///< particles that may need softening (the group's own included): x, y, z, mass, support
  std::vector<uint32_t> near_index;  ///< tree positions of `near`, to skip self-interaction

  void clear() {
    nodes.clear();
    trunc.clear();
    soft.clear();
    far.clear();
    near.clear();
    near_index.clear();
  }
};

inline float box_gap2(const float alo[3], const float ahi[3], const float blo[3], const float bhi[3]) {
  float s = 0;
  for (int d = 0; d < 3; ++d) {
    const float g = std::max({0.0f, blo[d] - ahi[d], alo[d] - bhi[d]});
    s += g * g;
  }
  return s;
}

}  // namespace

/// One walk group: its targets' box (double centre, single-precision extents rounded
/// outward) and the softening and |a_old| bounds the opening test reads. Sent as is to
/// the processes that sum their particles for it.
struct GroupGeometry {
  double c[3];          // centre of the targets' bounding box
  float lo[3], hi[3], cf[3], ext[3];
  float hmax = 0;       // largest softening support among the group's targets
  float hmin = 0;       // smallest softening support among the group's targets
  float amin = 0;       // smallest |a_old| among targets (relative criterion)
};

/// This process's active groups, kept for the exchange with the other processes.
struct GravityTargets {
  std::vector<uint32_t> node;         ///< each group's tree node
  std::vector<GroupGeometry> geometry;
  std::vector<uint32_t> begin;        ///< group gg's targets are targets[begin[gg] .. begin[gg + 1])
  std::vector<uint32_t> targets;      ///< tree positions
  std::vector<uint32_t> list_length;  ///< interactions of each of group gg's targets on this tree
};

namespace {

/// The periodic box of a TreePM walk: side (0: isolated) and the tree's cut-off radius.
struct Periodic {
  float box = 0, cutoff2 = 0;
  /// d moved to its nearest image.
  float wrap(float d) const { return nearest_image(d, box); }
};

/// TreePM's short-range walk (an isolated one without a mesh) and the split's alpha = 1 / (2 r_s).
Periodic short_range(const std::optional<ParticleMesh>& pm, double box, double cutoff_in_split, float& alpha) {
  Periodic per;
  alpha = 0;
  if (pm) {
    per.box = float(box);
    const float cutoff = float(cutoff_in_split * pm->split());
    per.cutoff2 = cutoff * cutoff;
    alpha = float(0.5 / pm->split());
  }
  return per;
}

/// What a group's walk does at one node.
struct Verdict {
  bool beyond_cutoff;  ///< periodic boxes: beyond the short-range force's reach, skipped
  bool accept;         ///< acts through its multipoles (Newtonian, or softened with one support)
  bool newtonian;      ///< outside every softening support of the pairs
};

inline Verdict judge(const WalkNode& w, const GroupGeometry& g, float theta2, float GoverAlpha, bool relative,
                     const Periodic& per) {
  Verdict v{false, false, false};
  // Smallest distance from the group's box to the node's centre of mass (nearest images
  // in a periodic box).
  float r2 = 0;
  for (int d = 0; d < 3; ++d) {
    const float t = std::max(0.0f, std::fabs(per.wrap(w.com[d] - g.cf[d])) - g.ext[d]);
    r2 += t * t;
  }
  const float hs = std::max(w.max_softening, g.hmax);
  float gap2 = 0;
  if (per.box > 0) {
    for (int d = 0; d < 3; ++d) {
      const float centre = 0.5f * (w.lo[d] + w.hi[d]), half = 0.5f * (w.hi[d] - w.lo[d]);
      const float t = std::max(0.0f, std::fabs(per.wrap(centre - g.cf[d])) - half - g.ext[d]);
      gap2 += t * t;
    }
    if (gap2 > per.cutoff2) {
      v.beyond_cutoff = true;
      return v;
    }
  } else {
    gap2 = box_gap2(g.lo, g.hi, w.lo, w.hi);
  }
  v.newtonian = gap2 > hs * hs;
  bool accept = false;
  if (w.count > 1) {
    if (relative)
      accept = w.side2 < r2 && GoverAlpha * w.mass * w.side2 <= g.amin * r2 * r2;
    else
      accept = w.side2 < theta2 * r2;
  }
  // A node inside the softening acts with one support for all its particles, max(h_target,
  // node maximum); that is every pair's max(h_i, h_j) when the node's supports are all
  // equal or none exceeds the smallest target's. Otherwise, or if the boxes touch, open it.
  const bool one_support = w.min_softening == w.max_softening || g.hmin >= w.max_softening;
  v.accept = accept && (v.newtonian || (one_support && gap2 > 0));
  return v;
}

/// An accepted node into the group's lists (a node of a tree here, or of one imported).
template <class Node>
inline void push_node(const Node& nd, const WalkNode& w, bool newtonian, const GroupGeometry& g,
                      const Periodic& per, Lists& L) {
  // Both lists start with centre of mass, mass and quadrupole; softened ones add more.
  auto push_multipoles = [&](auto& cols) {
    const size_t k = cols.push();
    for (int d = 0; d < 3; ++d) cols[d][k] = per.wrap(float(nd.com[d] - g.c[d]));
    cols[3][k] = w.mass;
    for (int q = 0; q < 6; ++q) cols[4 + q][k] = nd.quad[q];
    return k;
  };
  if (newtonian && per.box > 0) {
    const size_t k = push_multipoles(L.trunc);
    L.trunc[10][k] = nd.second_moment;
  } else if (newtonian) {
    push_multipoles(L.nodes);
  } else {
    const size_t k = push_multipoles(L.soft);
    L.soft[10][k] = nd.second_moment;
    L.soft[11][k] = w.max_softening;
  }
}

/// A process's own tree, as build_lists reads it (raw arrays, so that the walk's loads are
/// those of a plain loop).
struct OwnTree {
  static constexpr bool kImported = false;
  explicit OwnTree(const Octree& tree)
      : nodes(tree.nodes().data()), n(static_cast<uint32_t>(tree.nodes().size())),
        P(tree.store_positions()), M(tree.store_masses()), O(tree.order().data()), C(tree.store_softening_classes()),
        CH(tree.class_softening()), H(tree.softening_in_tree_order()) {}
  const OctreeNode* nodes;
  uint32_t n;
  const double *P, *M;  // in store order, read through O
  const uint32_t* O;
  const uint8_t* C;  // the softening classes in store order (CH their supports), or nullptr and H in tree order
  const float *CH, *H;
  uint32_t size() const { return n; }
  const WalkNode& walk_node(uint32_t i) const { return nodes[i].walk; }
  const OctreeNode& node(uint32_t i) const { return nodes[i]; }
  bool pruned(uint32_t) const { return false; }
  uint32_t end(uint32_t i) const { return nodes[i].end(); }
  double x(uint32_t p) const { return P[3 * size_t(O[p])]; }
  double y(uint32_t p) const { return P[3 * size_t(O[p]) + 1]; }
  double z(uint32_t p) const { return P[3 * size_t(O[p]) + 2]; }
  double m(uint32_t p) const { return M[O[p]]; }
  double h(uint32_t p) const { return C ? CH[C[O[p]]] : H[p]; }
};

/// The interaction lists of group g on nodes [first, last) of a tree, a subtree or the whole
/// (OwnTree, or ImportedTree: the part of another process's tree that this process's groups
/// open), appended to L. Returns false if the walk had to open a node the import left out,
/// which the import's conservative test rules out. Not inlined,
/// as it was before it served two kinds of tree: inlined, it changed how the walks' sums
/// compile, their bits and their speed (half as fast on one process).
template <class Tree>
[[gnu::noinline]] bool build_lists(const Tree& tree, uint32_t first, uint32_t last, const GroupGeometry& g,
                                   const GravityParams& prm, bool relative, const Periodic& per, Lists& L) {
  const float theta2 = float(prm.theta * prm.theta);
  const float GoverAlpha = float(prm.G / prm.force_tolerance);
  for (uint32_t i = first; i < last;) {
    const WalkNode& w = tree.walk_node(i);
    const Verdict v = judge(w, g, theta2, GoverAlpha, relative, per);
    if (v.beyond_cutoff) {
      i = w.skip;
      continue;
    }
    const bool newtonian = v.newtonian;
    if (v.accept) {
      push_node(tree.node(i), w, newtonian, g, per, L);
      i = w.skip;
      continue;
    }
    if constexpr (Tree::kImported)
      if (tree.pruned(i)) return false;
    if (w.leaf) {
      const auto& nd = tree.node(i);
      for (uint32_t p = nd.begin; p < tree.end(i); ++p) {
        const float dx = per.wrap(float(tree.x(p) - g.c[0])), dy = per.wrap(float(tree.y(p) - g.c[1])),
                    dz = per.wrap(float(tree.z(p) - g.c[2]));
        if (newtonian) {
          const size_t k = L.far.push();
          L.far[0][k] = dx; L.far[1][k] = dy; L.far[2][k] = dz; L.far[3][k] = float(tree.m(p));
        } else {
          const size_t k = L.near.push();
          L.near[0][k] = dx; L.near[1][k] = dy; L.near[2][k] = dz; L.near[3][k] = float(tree.m(p));
          L.near[4][k] = float(tree.h(p));
          L.near_index.push_back(Tree::kImported ? UINT32_MAX : p);  // another process's: never a target
        }
      }
      i = w.skip;
    } else {
      ++i;
    }
  }
  return true;
}

/// Q d and d.Q.d for a symmetric quadrupole stored as (xx, xy, xz, yy, yz, zz).
struct QuadrupoleContraction {
  float x, y, z, dqd;
};
inline QuadrupoleContraction quadrupole_contraction(float xx, float xy, float xz, float yy, float yz, float zz,
                                                    float dx, float dy, float dz) {
  const float qx = xx * dx + xy * dy + xz * dz;
  const float qy = xy * dx + yy * dy + yz * dz;
  const float qz = xz * dx + yz * dy + zz * dz;
  return {qx, qy, qz, dx * qx + dy * qy + dz * qz};
}

/// erfc(x) for x >= 0 to 1.5e-7 absolute (Abramowitz & Stegun 7.1.26), given e^{-x^2}: a
/// polynomial the SIMD loops can take, where std::erfc would not vectorise.
inline float erfc_with(float x, float exp_mx2) {
  const float t = 1.0f / (1.0f + 0.3275911f * x);
  return t * (0.254829592f + t * (-0.284496736f + t * (1.421413741f + t * (-1.453152027f + t * 1.061405429f)))) *
         exp_mx2;
}

/// The short-range pair of TreePM: Phi_T = -erfc(alpha r) / r (alpha = 1 / 2 r_s) and its
/// radial functions g1 = Phi'/r, g2 = g1'/r, g3 = g2'/r (the Newtonian ones times the
/// truncation; docs/physics.md#treepm).
struct Truncated {
  float phi, g1, g2, g3;
};
inline Truncated truncated_terms(float r2, float alpha) {
  const float r = std::sqrt(r2), rinv = 1.0f / r, rinv2 = rinv * rinv;
  const float x = alpha * r, e = std::exp(-x * x), erfc = erfc_with(x, e);
  const float c = 1.1283791671f * alpha;  // 2 alpha / sqrt(pi)
  const float a2 = alpha * alpha;
  const float ce = c * e;
  Truncated t;
  t.phi = -erfc * rinv;
  t.g1 = (erfc * rinv + ce) * rinv2;
  t.g2 = (-3 * erfc * rinv * rinv2 - 3 * ce * rinv2 - 2 * ce * a2) * rinv2;
  t.g3 = (15 * erfc * rinv * rinv2 * rinv2 + 15 * ce * rinv2 * rinv2 + 10 * ce * a2 * rinv2 + 4 * ce * a2 * a2) *
         rinv2;
  return t;
}

/// What the mesh adds at separation r, erf(alpha r) / r, taken back out of a softened pair:
/// its potential and g1 (a series where the closed form cancels).
inline void long_range_correction(float r2, float alpha, float& phi, float& g1) {
  const float c = 1.1283791671f * alpha, a2 = alpha * alpha, x2 = a2 * r2;
  if (x2 < 2.5e-3f) {
    phi = c * (1 - x2 / 3 + x2 * x2 / 10);
    g1 = c * a2 * (-2.0f / 3 + 0.4f * x2);
    return;
  }
  const float r = std::sqrt(r2), x = alpha * r, e = std::exp(-x * x), erf = 1 - erfc_with(x, e);
  phi = erf / r;
  g1 = (c * r * e - erf) / (r2 * r);
}

/// Sums the lists for one target at (x, y, z) relative to the group centre (G = 1). In a
/// periodic box (kPeriodic) every pair has the short-range force of TreePM: accepted nodes
/// the truncated kernel, softened pairs their spline kernel less the part the mesh supplies
/// (exact in the monopole), and the mesh's self-potential is taken back out.
// Inlined at every call, so that the one-process walk compiles as it always has although the
// walk for other processes' targets calls it too (FMA contraction follows inlining:
// docs/architecture.md, bit-identical refactoring).
template <bool kPeriodic>
[[gnu::always_inline]] inline void sum_lists(const Lists& L, float x, float y, float z, float h_self, uint32_t self, float m_self, float alpha,
               double out[4]) {
  float ax = 0, ay = 0, az = 0, phi = 0;
  const float sixth = 1.0f / 6.0f;
  const size_t nn = L.nodes.n;
  const float *nx = L.nodes[0], *ny = L.nodes[1], *nz = L.nodes[2], *nm = L.nodes[3];
  const float *q0 = L.nodes[4], *q1 = L.nodes[5], *q2 = L.nodes[6], *q3 = L.nodes[7], *q4 = L.nodes[8],
              *q5 = L.nodes[9];
#pragma omp simd reduction(+ : ax, ay, az, phi)
  for (size_t k = 0; k < nn; ++k) {
    const float dx = x - nx[k], dy = y - ny[k], dz = z - nz[k];
    const float r2 = dx * dx + dy * dy + dz * dz;
    const float rinv = 1.0f / std::sqrt(r2);
    const float rinv2 = rinv * rinv;
    const float mr3 = nm[k] * rinv * rinv2;
    const auto [qx, qy, qz, rqr] = quadrupole_contraction(q0[k], q1[k], q2[k], q3[k], q4[k], q5[k], dx, dy, dz);
    const float rinv5 = rinv * rinv2 * rinv2;
    const float fq = 2.5f * rqr * rinv5 * rinv2;
    phi -= nm[k] * rinv + 0.5f * rqr * rinv5;
    ax += -mr3 * dx + qx * rinv5 - fq * dx;
    ay += -mr3 * dy + qy * rinv5 - fq * dy;
    az += -mr3 * dz + qz * rinv5 - fq * dz;
  }
  if constexpr (kPeriodic) {
    const size_t nt = L.trunc.n;
    const float *tx = L.trunc[0], *ty = L.trunc[1], *tz = L.trunc[2], *tm = L.trunc[3];
    const float *t0 = L.trunc[4], *t1 = L.trunc[5], *t2 = L.trunc[6], *t3 = L.trunc[7], *t4 = L.trunc[8],
                *t5 = L.trunc[9], *ts = L.trunc[10];
#pragma omp simd reduction(+ : ax, ay, az, phi)
    for (size_t k = 0; k < nt; ++k) {
      const float dx = x - tx[k], dy = y - ty[k], dz = z - tz[k];
      const float r2 = dx * dx + dy * dy + dz * dz;
      const Truncated t = truncated_terms(r2, alpha);
      const auto [qx, qy, qz, rqr] = quadrupole_contraction(t0[k], t1[k], t2[k], t3[k], t4[k], t5[k], dx, dy, dz);
      // The expansion of the softened multipoles below, with the truncated kernel's radial
      // functions (the second moment S no longer drops out: the potential is not harmonic).
      phi += tm[k] * t.phi + sixth * (t.g2 * rqr + ts[k] * (r2 * t.g2 + 3 * t.g1));
      const float radial = tm[k] * t.g1 + sixth * (t.g3 * rqr + ts[k] * (5 * t.g2 + r2 * t.g3));
      const float cq = 2 * sixth * t.g2;
      ax -= radial * dx + cq * qx;
      ay -= radial * dy + cq * qy;
      az -= radial * dz + cq * qz;
    }
  }
  // Softened multipoles: Phi = P(u)/h per unit mass, and with the radial functions
  // g1 = Phi'/r, g2 = g1'/r, g3 = g2'/r the Taylor expansion about the node's centre of mass
  // gives phi = M Phi + g2 dQd / 6 + S (r^2 g2 + 3 g1) / 6 and
  // a = -M g1 d - [g3 dQd d + 2 g2 Q d + S (5 g2 + r^2 g3) d] / 6 (Q traceless, S = sum m s^2).
  const size_t nsn = L.soft.n;
  const float *tx = L.soft[0], *ty = L.soft[1], *tz = L.soft[2], *tm = L.soft[3];
  const float *t0 = L.soft[4], *t1 = L.soft[5], *t2 = L.soft[6], *t3 = L.soft[7], *t4 = L.soft[8],
              *t5 = L.soft[9], *ts = L.soft[10], *th = L.soft[11];
#pragma omp simd reduction(+ : ax, ay, az, phi)
  for (size_t k = 0; k < nsn; ++k) {
    const float dx = x - tx[k], dy = y - ty[k], dz = z - tz[k];
    const float r2 = dx * dx + dy * dy + dz * dz;
    const float h = std::max(h_self, th[k]);
    const float hinv = 1.0f / h, hinv2 = hinv * hinv, hinv3 = hinv * hinv2, hinv5 = hinv3 * hinv2;
    const SplineTerms<float> s = spline_multipole_terms(std::sqrt(r2) * hinv);
    const float g1 = s.q1 * hinv3, g2 = s.q2 * hinv5, g3r2 = s.q3u2 * hinv5;
    const auto [qx, qy, qz, rqr] = quadrupole_contraction(t0[k], t1[k], t2[k], t3[k], t4[k], t5[k], dx, dy, dz);
    float cphi = 0, cg1 = 0;
    if constexpr (kPeriodic) long_range_correction(r2, alpha, cphi, cg1);
    phi += tm[k] * (s.P * hinv + cphi) + sixth * (g2 * rqr + ts[k] * (r2 * g2 + 3 * g1));
    const float radial = tm[k] * (g1 + cg1) + sixth * (g3r2 * rqr / r2 + ts[k] * (5 * g2 + g3r2));
    const float cq = 2 * sixth * g2;
    ax -= radial * dx + cq * qx;
    ay -= radial * dy + cq * qy;
    az -= radial * dz + cq * qz;
  }
  const size_t np = L.far.n;
  const float *px = L.far[0], *py = L.far[1], *pz = L.far[2], *pm = L.far[3];
#pragma omp simd reduction(+ : ax, ay, az, phi)
  for (size_t k = 0; k < np; ++k) {
    const float dx = x - px[k], dy = y - py[k], dz = z - pz[k];
    const float r2 = dx * dx + dy * dy + dz * dz;
    if constexpr (kPeriodic) {
      const Truncated t = truncated_terms(r2, alpha);
      phi += pm[k] * t.phi;
      ax -= pm[k] * t.g1 * dx;
      ay -= pm[k] * t.g1 * dy;
      az -= pm[k] * t.g1 * dz;
    } else {
      const float rinv = 1.0f / std::sqrt(r2);
      const float mr = pm[k] * rinv;
      const float mr3 = mr * rinv * rinv;
      phi -= mr;
      ax -= mr3 * dx;
      ay -= mr3 * dy;
      az -= mr3 * dz;
    }
  }
  // Particles within a softening length; the target itself is in this list with its mass
  // masked to zero, so that the loop vectorises.
  const size_t ns = L.near.n;
  const float *sx = L.near[0], *sy = L.near[1], *sz = L.near[2], *sm = L.near[3], *sh = L.near[4];
  const uint32_t* sid = L.near_index.data();
#pragma omp simd reduction(+ : ax, ay, az, phi)
  for (size_t k = 0; k < ns; ++k) {
    const float dx = x - sx[k], dy = y - sy[k], dz = z - sz[k];
    const float r2 = dx * dx + dy * dy + dz * dz;
    const float hinv = 1.0f / std::max(h_self, sh[k]);
    const SplineTerms<float> s = spline_multipole_terms(std::sqrt(r2) * hinv);
    const float m = sid[k] == self ? 0.0f : sm[k];
    float cphi = 0, cg1 = 0;
    if constexpr (kPeriodic) long_range_correction(r2, alpha, cphi, cg1);
    const float f = m * (s.q1 * hinv * hinv * hinv + cg1);
    phi += m * (s.P * hinv + cphi);
    ax -= f * dx;
    ay -= f * dy;
    az -= f * dz;
  }
  // The mesh's potential includes the particle's own mass, -m erf(alpha r)/r at r = 0.
  if constexpr (kPeriodic) phi += m_self * 1.1283791671f * alpha;
  out[0] = ax; out[1] = ay; out[2] = az; out[3] = phi;
}

}  // namespace

template <class Build>
GravityStats Gravity::sum_groups(ParticleStore& p, const Octree& tree, GravityTargets& own, Build&& build) const {
  const double G = params_.G;
  float alpha = 0;
  short_range(pm_, box_, params_.pm_cutoff, alpha);
  const auto& order = tree.order();
  const size_t n_groups = own.geometry.size();
  uint64_t node_int = 0, part_int = 0, incomplete = 0;
  own.list_length.assign(n_groups, 0);
#pragma omp parallel reduction(+ : node_int, part_int, incomplete)
  {
    Lists L;
#pragma omp for schedule(dynamic, 4)
    for (size_t gg = 0; gg < n_groups; ++gg) {
      const GroupGeometry& g = own.geometry[gg];
      L.clear();
      if (!build(g, L)) ++incomplete;
      for (uint32_t t = own.begin[gg]; t < own.begin[gg + 1]; ++t) {
        const uint32_t k = own.targets[t];
        double out[4];
        const double* q = tree.position(k);
        const float tx = float(q[0] - g.c[0]), ty = float(q[1] - g.c[1]), tz = float(q[2] - g.c[2]);
        if (pm_)
          sum_lists<true>(L, tx, ty, tz, tree.softening(k), k, float(tree.mass(k)), alpha, out);
        else
          sum_lists<false>(L, tx, ty, tz, tree.softening(k), k, 0.0f, 0.0f, out);
        const uint32_t i = order[k];
        p.acc[i] = Vec3(G * out[0], G * out[1], G * out[2]);
        p.pot[i] = G * out[3];
      }
      const size_t nt = own.begin[gg + 1] - own.begin[gg];
      node_int += (L.nodes.n + L.trunc.n + L.soft.n) * nt;
      part_int += (L.far.n + L.near.n) * nt - nt;
      own.list_length[gg] = uint32_t(L.nodes.n + L.trunc.n + L.soft.n + L.far.n + L.near.n);
    }
  }
  if (incomplete > 0)
    throw std::logic_error("Gravity::compute: " + std::to_string(incomplete) +
                           " groups opened nodes that another process's import left out");
  GravityStats s;
  s.node_interactions = node_int;
  s.particle_interactions = part_int;
  return s;
}


GravityStats Gravity::compute(ParticleStore& p, const Octree& tree, const std::vector<uint32_t>& active,
                              bool use_old_acc) {
  const auto t0 = std::chrono::steady_clock::now();
  GravityTargets own = groups_of(p, tree, active);
  const bool relative = params_.opening == OpeningCriterion::relative && use_old_acc;
  float alpha = 0;
  const Periodic per = short_range(pm_, box_, params_.pm_cutoff, alpha);
  const OwnTree whole{tree};
  GravityStats s = sum_groups(p, tree, own, [&](const GroupGeometry& g, Lists& L) {
    return build_lists(whole, 0, whole.size(), g, params_, relative && g.amin > 0, per, L);
  });
  s.active = active.size();
  static const ProcessGroup alone;
  add_long_range(p, active, alone);
  s.build_seconds = build_seconds_;
  s.walk_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

GravityTargets Gravity::groups_of(const ParticleStore& p, const Octree& tree,
                                  const std::vector<uint32_t>& active) const {
  const size_t n = p.size();
  const auto& order = tree.order();
  // The tree reads the store's positions, masses and softening classes where they lie: built
  // over these arrays.
  if (tree.size() != n || tree.store_positions() != packed_doubles(p.pos) || tree.store_masses() != p.mass.data() ||
      (tree.store_softening_classes() && tree.store_softening_classes() != p.softening_class.data()))
    throw std::logic_error("Gravity::compute: the tree is stale (built over other particles)");

  // Active flags in tree order (through flags in store order: no inverse of the order).
  std::vector<uint8_t> is_active(n, 0);
  {
    std::vector<uint8_t> active_in_store(n, 0);
    for (uint32_t i : active) active_in_store[i] = 1;
    for (size_t k = 0; k < n; ++k) is_active[k] = active_in_store[order[k]];
  }

  const auto& nodes = tree.nodes();
  GravityTargets own;
  for (uint32_t gi : tree.groups(params_.group_size)) {
    const auto& nd = nodes[gi];
    for (uint32_t k = nd.begin; k < nd.end(); ++k)
      if (is_active[k]) { own.node.push_back(gi); break; }
  }
  const size_t n_groups = own.node.size();
  own.geometry.resize(n_groups);
  own.begin.assign(n_groups + 1, 0);
  own.targets.reserve(active.size());
  for (size_t gg = 0; gg < n_groups; ++gg) {
    const OctreeNode& nd = nodes[own.node[gg]];
    for (uint32_t k = nd.begin; k < nd.end(); ++k)
      if (is_active[k]) own.targets.push_back(k);
    own.begin[gg + 1] = uint32_t(own.targets.size());
  }
#pragma omp parallel for schedule(static)
  for (size_t gg = 0; gg < n_groups; ++gg) {
    GroupGeometry& g = own.geometry[gg];
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    double hmax = 0, hmin = HUGE_VAL, amin = HUGE_VAL;
    for (uint32_t t = own.begin[gg]; t < own.begin[gg + 1]; ++t) {
      const uint32_t k = own.targets[t];
      const double* q = tree.position(k);
      for (int d = 0; d < 3; ++d) { lo[d] = std::min(lo[d], q[d]); hi[d] = std::max(hi[d], q[d]); }
      hmax = std::max(hmax, double(tree.softening(k)));
      hmin = std::min(hmin, double(tree.softening(k)));
      amin = std::min(amin, p.acc[order[k]].norm());
    }
    for (int d = 0; d < 3; ++d) {
      g.c[d] = 0.5 * (lo[d] + hi[d]);
      g.cf[d] = float(g.c[d]);
      // Round the box outward so that single precision never makes it smaller.
      g.lo[d] = float_below(lo[d]);
      g.hi[d] = float_above(hi[d]);
      g.ext[d] = float_above(0.5 * (hi[d] - lo[d]));
    }
    g.hmax = float(hmax);
    g.hmin = float(hmin);
    g.amin = float(amin);
  }
  return own;
}

void Gravity::add_long_range(ParticleStore& p, const std::vector<uint32_t>& active, const ProcessGroup& processes) {
  if (!pm_) return;
  const size_t n = p.size();
  // The long-range part changes on the scale of the mesh: it is computed when every
  // particle is active (a synchronisation point, as GADGET's PM step) and held for the
  // steps in between, where the tree supplies the short-range part afresh. On several
  // processes, when every process's are.
  std::vector<Vec3>().swap(long_change_);
  bool renew = active.size() == n || long_acc_.size() != n;
  if (processes.size() > 1)
    renew = processes.sum(uint64_t(active.size())) == processes.sum(uint64_t(n)) || processes.any(long_acc_.size() != n);
  if (renew) {
    // The held part becomes the change (new minus held, in place): no third array.
    if (long_acc_.size() == n) long_change_.swap(long_acc_);
    long_acc_.assign(n, Vec3::Zero());
    long_pot_.assign(n, 0.0);
    std::vector<uint32_t> all(n);
    for (size_t i = 0; i < n; ++i) all[i] = static_cast<uint32_t>(i);
    pm_->add_long_range(p, all, long_acc_, long_pot_, processes);
    for (size_t i = 0; i < long_change_.size(); ++i) long_change_[i] = long_acc_[i] - long_change_[i];
  }
  for (uint32_t i : active) {
    p.acc[i] += long_acc_[i];
    p.pot[i] += long_pot_[i];
  }
}

namespace {

/// A box around this process's active groups in one cell of its tree, sent to the processes
/// whose top leaves it may open, which return the part of their subtrees that groups inside
/// can open: bounds on everything judge() reads of a group.
struct ImportBox {
  float lo[3], hi[3];
  float hmax, hmin;  ///< the groups' largest and smallest softening supports
  float amin;        ///< the smallest |a_old| of the groups on the relative criterion
  uint8_t geometric, relative;  ///< whether some group inside uses that criterion
};

/// A node of an imported tree, with what build_lists and push_node read. The walk's skip is
/// renumbered in the imported tree; a node whose subtree (or leaf's particles) was left out,
/// since every group of the boxes accepts it, is `pruned`.
struct ImportedNode {
  WalkNode walk;
  double com[3];
  float quad[6], second_moment;
  uint32_t begin, end;  ///< the imported particles of an opened leaf (else empty)
  uint32_t pruned;
};

struct ImportedParticle {
  double x[3];
  float m, h;
};

/// Another process's tree as far as it was imported, as build_lists reads it.
struct ImportedTree {
  static constexpr bool kImported = true;
  const ImportedNode* nodes = nullptr;
  uint32_t n = 0;
  const ImportedParticle* particles = nullptr;
  uint32_t size() const { return n; }
  const WalkNode& walk_node(uint32_t i) const { return nodes[i].walk; }
  const ImportedNode& node(uint32_t i) const { return nodes[i]; }
  bool pruned(uint32_t i) const { return nodes[i].pruned != 0; }
  uint32_t end(uint32_t i) const { return nodes[i].end; }
  double x(uint32_t p) const { return particles[p].x[0]; }
  double y(uint32_t p) const { return particles[p].x[1]; }
  double z(uint32_t p) const { return particles[p].x[2]; }
  double m(uint32_t p) const { return particles[p].m; }
  double h(uint32_t p) const { return particles[p].h; }
};

/// Whether no group inside box b opens node w: each accepts it or finds it beyond the
/// cut-off. judge()'s tests made on the box (which holds the groups' boxes and bounds their
/// supports and |a_old|), in double precision and with the box widened by 1e-5 of the
/// coordinates, far more than judge()'s single-precision rounding, so the test is conservative.
bool closed_for_box(const WalkNode& w, const ImportBox& b, float theta2, float GoverAlpha, const Periodic& per) {
  double scale = per.box;
  for (int d = 0; d < 3; ++d)
    scale = std::max({scale, std::fabs(double(b.lo[d])), std::fabs(double(b.hi[d])), std::fabs(double(w.com[d]))});
  const double slack = 1e-5 * scale, box = per.box;
  double r2 = 0, gap2 = 0;
  for (int d = 0; d < 3; ++d) {
    const double c = 0.5 * (double(b.lo[d]) + b.hi[d]), e = 0.5 * (double(b.hi[d]) - b.lo[d]) + slack;
    const double t = std::max(0.0, std::fabs(nearest_image(double(w.com[d]) - c, box)) - e);
    r2 += t * t;
    const double to_node = nearest_image(0.5 * (double(w.lo[d]) + w.hi[d]) - c, box);
    const double g = std::max(0.0, std::fabs(to_node) - 0.5 * (double(w.hi[d]) - w.lo[d]) - e);
    gap2 += g * g;
  }
  if (box > 0 && gap2 > per.cutoff2) return true;
  if (w.count <= 1) return false;  // a lone particle goes to the lists as itself
  bool accept = true;
  if (b.geometric) accept = w.side2 < theta2 * r2;
  if (b.relative) accept = accept && w.side2 < r2 && double(GoverAlpha) * w.mass * w.side2 <= b.amin * r2 * r2;
  const double hs = std::max(w.max_softening, b.hmax);
  const bool newtonian = gap2 > hs * hs;
  const bool one_support = w.min_softening == w.max_softening || b.hmin >= w.max_softening;
  return accept && (newtonian || (one_support && gap2 > 0));
}

/// The nodes of this process's subtree at `root` that groups in `boxes` open, in the tree's
/// order: those that some box opens and all of whose ancestors below the root it opened.
std::vector<uint32_t> nodes_opened(const Octree& tree, uint32_t root, const ImportBox* boxes, size_t n_boxes,
                                   float theta2, float GoverAlpha, const Periodic& per) {
  const auto& nodes = tree.nodes();
  const uint32_t end = nodes[root].walk.skip;
  auto walk = [&](uint32_t i) -> const WalkNode& { return nodes[i].walk; };
  std::vector<uint8_t> open(end - root, 0);
  for (size_t b = 0; b < n_boxes; ++b)
    for (uint32_t i = root; i < end;) {
      if (closed_for_box(walk(i), boxes[b], theta2, GoverAlpha, per)) {
        i = walk(i).skip;
        continue;
      }
      open[i - root] = 1;
      i = walk(i).leaf ? walk(i).skip : i + 1;
    }
  std::vector<uint32_t> opened;
  for (uint32_t i = root; i < end; ++i)
    if (open[i - root]) opened.push_back(i);
  return opened;
}

/// The part of this process's tree that another process's groups can open (their locally
/// essential tree) below the roots they asked for, given the nodes they open: every node
/// all of whose ancestors below its root they open, in the tree's order, whether they open
/// it, and the particles of the leaves they open.
struct TreeImport {
  std::vector<uint32_t> nodes;
  std::vector<uint8_t> open;  ///< by entry of `nodes`
  size_t particles = 0;
};

/// `roots` ascending, none inside another's subtree; `opened` ascending.
TreeImport tree_import(const Octree& tree, const std::vector<uint32_t>& roots, const std::vector<uint32_t>& opened) {
  TreeImport im;
  const auto& nodes = tree.nodes();
  // A node's subtree ends where its skip points; that node is a later sibling of it or of an
  // ancestor, so it is taken whenever the node is. The walk goes forward, as `opened` does.
  size_t p = 0;
  for (uint32_t root : roots)
    for (uint32_t i = root, end = nodes[root].walk.skip; i < end;) {
      while (p < opened.size() && opened[p] < i) ++p;
      const bool open = p < opened.size() && opened[p] == i;
      im.nodes.push_back(i);
      im.open.push_back(open);
      if (open && nodes[i].walk.leaf) im.particles += nodes[i].walk.count;
      i = open && !nodes[i].walk.leaf ? i + 1 : nodes[i].walk.skip;
    }
  return im;
}

/// What the walks read of a node (walk line and multipoles), with no particles.
ImportedNode imported_copy(const OctreeNode& nd) {
  ImportedNode out{};
  out.walk = nd.walk;
  for (int d = 0; d < 3; ++d) out.com[d] = nd.com[d];
  for (int q = 0; q < 6; ++q) out.quad[q] = nd.quad[q];
  out.second_moment = nd.second_moment;
  return out;
}

/// Appends an import to `nodes_out` and `particles_out`, its indices counted from where it
/// starts in them. Each root's subtree ends at its root's skip.
void write_import(const Octree& tree, const TreeImport& im, std::vector<ImportedNode>& nodes_out,
                  std::vector<ImportedParticle>& particles_out) {
  const size_t particle_base = particles_out.size();
  // A skip points past the subtree to a node the import holds, or past the root's subtree
  // (the next root, or the end).
  auto renumbered = [&](uint32_t i) {
    return static_cast<uint32_t>(std::lower_bound(im.nodes.begin(), im.nodes.end(), i) - im.nodes.begin());
  };
  for (size_t e = 0; e < im.nodes.size(); ++e) {
    const OctreeNode& nd = tree.nodes()[im.nodes[e]];
    ImportedNode& out = nodes_out.emplace_back(imported_copy(nd));
    out.walk.skip = renumbered(nd.walk.skip);
    out.pruned = !im.open[e];
    out.begin = out.end = static_cast<uint32_t>(particles_out.size() - particle_base);
    if (im.open[e] && nd.walk.leaf) {
      for (uint32_t k = nd.begin; k < nd.end(); ++k) {
        const double* q = tree.position(k);
        particles_out.push_back(ImportedParticle{{q[0], q[1], q[2]}, float(tree.mass(k)), tree.softening(k)});
      }
      out.end = static_cast<uint32_t>(particles_out.size() - particle_base);
    }
  }
}

/// A node of a process's tree that is a leaf of the top tree every process holds: a cell
/// that holds only this process's particles of its softening class, or a leaf of its tree
/// (at most leaf_size particles) whose cell other processes' particles may share.
struct TopLeaf {
  ImportedNode node;    ///< what the walks read of it (skip, begin, end and pruned unused)
  double root_side;     ///< of the owner's tree's cube, which every process's must share
  uint64_t first_key;   ///< the cell's first key (Octree::cell_key)
  float support_class;  ///< the one softening support of its class's subtree, or -1 for several
  int32_t level;        ///< 0: the root cube
  int32_t owner;
  uint32_t owner_node;  ///< its index in the owner's tree
};

/// This process's top leaves, in its tree's order.
std::vector<TopLeaf> top_leaves(const Octree& tree, int me) {
  std::vector<TopLeaf> out;
  const auto& nodes = tree.nodes();
  if (nodes.empty()) return out;
  constexpr int bits = Octree::cell_bits;
  auto key_at = [&](uint32_t k) { return tree.cell_key(tree.position(k)); };
  // In one class's subtree, whose keys run from lo to hi, a cell strictly inside (lo, hi)
  // holds no other process's particles of the class (each process's particles are a run
  // of the curve): a top leaf whole. A cell holding lo or hi may be shared: opened, down to
  // the leaf that holds the end.
  auto visit = [&](auto& self, uint32_t i, int level, float cls, uint64_t lo, uint64_t hi) -> void {
    const OctreeNode& nd = nodes[i];
    const int shift = 3 * (bits - level);
    const uint64_t first = key_at(nd.begin) >> shift << shift, last = first + ((uint64_t(1) << shift) - 1);
    if ((lo < first && last < hi) || nd.walk.leaf) {
      out.push_back(TopLeaf{imported_copy(nd), tree.root_side(), first, cls, level, me, i});
      return;
    }
    for (uint32_t ch = i + 1; ch < nd.walk.skip; ch = nodes[ch].walk.skip) self(self, ch, level + 1, cls, lo, hi);
  };
  auto class_subtree = [&](uint32_t i) {
    const WalkNode& w = nodes[i].walk;
    const float cls = w.min_softening == w.max_softening ? w.max_softening : -1.0f;
    visit(visit, i, 0, cls, key_at(nodes[i].begin), key_at(nodes[i].end() - 1));
  };
  if (tree.split_by_class())
    for (uint32_t ch = 1; ch < nodes[0].walk.skip; ch = nodes[ch].walk.skip) class_subtree(ch);
  else
    class_subtree(0);
  return out;
}

/// A node of the top tree: a cell above the processes' top leaves, its moments summed from
/// theirs, or one of the leaves.
struct TopNode {
  ImportedNode node;  ///< walk.skip in the top tree; walk.leaf: a process's top leaf
  int32_t owner = -1;  ///< the process of every leaf in its subtree, or -1 where they are several
  uint32_t owner_node = 0;  ///< a leaf's node in its owner's tree
};

/// Top node i's moments from its children's, as the tree sums a node's (parallel axes).
void sum_children(std::vector<TopNode>& t, uint32_t i, float side2) {
  ImportedNode& nd = t[i].node;
  WalkNode& w = nd.walk;
  double mass = 0, c[3] = {0, 0, 0}, quad[6] = {0, 0, 0, 0, 0, 0}, second = 0;
  w.count = 0;
  w.has_sph = 0;
  w.max_softening = 0;
  w.min_softening = HUGE_VALF;
  for (int d = 0; d < 3; ++d) { w.lo[d] = HUGE_VALF; w.hi[d] = -HUGE_VALF; }
  t[i].owner = t[i + 1].owner;
  for (uint32_t ch = i + 1; ch < w.skip; ch = t[ch].node.walk.skip) {
    const ImportedNode& cn = t[ch].node;
    if (t[ch].owner != t[i].owner) t[i].owner = -1;
    const double m = cn.walk.mass;
    mass += m;
    for (int d = 0; d < 3; ++d) {
      c[d] += m * cn.com[d];
      w.lo[d] = std::min(w.lo[d], cn.walk.lo[d]);
      w.hi[d] = std::max(w.hi[d], cn.walk.hi[d]);
    }
    w.count += cn.walk.count;
    w.has_sph |= cn.walk.has_sph;
    w.max_softening = std::max(w.max_softening, cn.walk.max_softening);
    w.min_softening = std::min(w.min_softening, cn.walk.min_softening);
  }
  for (int d = 0; d < 3; ++d) c[d] = mass > 0 ? c[d] / mass : 0.5 * (double(w.lo[d]) + w.hi[d]);
  for (uint32_t ch = i + 1; ch < w.skip; ch = t[ch].node.walk.skip) {
    const ImportedNode& cn = t[ch].node;
    for (int q = 0; q < 6; ++q) quad[q] += cn.quad[q];
    second += cn.second_moment;
    add_point_moments(cn.walk.mass, cn.com[0] - c[0], cn.com[1] - c[1], cn.com[2] - c[2], quad, second);
  }
  for (int d = 0; d < 3; ++d) {
    nd.com[d] = c[d];
    w.com[d] = float(c[d]);
  }
  for (int q = 0; q < 6; ++q) nd.quad[q] = float(quad[q]);
  nd.second_moment = float(second);
  w.mass = float(mass);
  w.side2 = side2;
  w.leaf = 0;
  nd.begin = nd.end = nd.pruned = 0;
}

/// The top tree's nodes of the cell of `level` whose keys start at `first` (a cube of half
/// side `half`), over the leaves l[0, n) inside it, sorted by first key and then level:
/// the leaves of the cell itself (several processes' may share one), then a node for each
/// child cell that holds leaves. A cell with one child cell and no leaf of its own is
/// left out: that child holds the same particles in a smaller cube.
void build_cell(const TopLeaf* l, size_t n, int level, uint64_t first, double half, std::vector<TopNode>& t) {
  constexpr int bits = Octree::cell_bits;
  size_t here = 0;
  while (here < n && l[here].level == level) ++here;
  auto push_leaf = [&](const TopLeaf& f) {
    TopNode& tn = t.emplace_back();
    tn.node = f.node;
    tn.node.walk.skip = uint32_t(t.size());
    tn.node.walk.leaf = 1;  // of the top tree (the owner's node may have children)
    tn.owner = f.owner;
    tn.owner_node = f.owner_node;
  };
  if (n == 1 && here == 1) {
    push_leaf(l[0]);
    return;
  }
  // The child cells' runs of leaves.
  std::array<size_t, 9> run{};
  run.fill(n);
  run[0] = here;
  if (level < bits) {
    const int shift = 3 * (bits - level - 1);
    for (uint64_t o = 1, e = here; o < 8; ++o) {
      while (e < n && l[e].first_key < first + (o << shift)) ++e;
      run[o] = e;
    }
    size_t nonempty = 0;
    for (int o = 0; o < 8; ++o) nonempty += run[o + 1] > run[o];
    if (here == 0 && nonempty == 1)
      for (int o = 0; o < 8; ++o)
        if (run[o + 1] > run[o]) return build_cell(l, n, level + 1, first + (uint64_t(o) << shift), 0.5 * half, t);
  }
  const uint32_t me = uint32_t(t.size());
  t.emplace_back();
  for (size_t k = 0; k < here; ++k) push_leaf(l[k]);
  if (level < bits) {
    const int shift = 3 * (bits - level - 1);
    for (int o = 0; o < 8; ++o)
      if (run[o + 1] > run[o])
        build_cell(l + run[o], run[o + 1] - run[o], level + 1, first + (uint64_t(o) << shift), 0.5 * half, t);
  }
  t[me].node.walk.skip = uint32_t(t.size());
  sum_children(t, me, float(4 * half * half));
}

/// The top tree over every process's top leaves, the same on each: one subtree over the
/// root cube for each softening class, below a root over them when there are several.
std::vector<TopNode> top_tree(std::vector<TopLeaf> leaves) {
  for (const TopLeaf& l : leaves)
    if (l.root_side != leaves.front().root_side)
      throw std::logic_error("Gravity::compute: the processes' trees are not built in one cube");
  const double root_side = leaves.empty() ? 0.0 : leaves.front().root_side;
  std::sort(leaves.begin(), leaves.end(), [](const TopLeaf& a, const TopLeaf& b) {
    if (a.support_class != b.support_class) return a.support_class < b.support_class;
    if (a.first_key != b.first_key) return a.first_key < b.first_key;
    if (a.level != b.level) return a.level < b.level;
    if (a.owner != b.owner) return a.owner < b.owner;
    return a.owner_node < b.owner_node;
  });
  std::vector<TopNode> t;
  if (leaves.empty()) return t;
  const bool several = leaves.front().support_class != leaves.back().support_class;
  if (several) t.emplace_back();
  for (size_t b = 0; b < leaves.size();) {
    size_t e = b;
    while (e < leaves.size() && leaves[e].support_class == leaves[b].support_class) ++e;
    build_cell(leaves.data() + b, e - b, 0, 0, 0.5 * root_side, t);
    b = e;
  }
  if (several) {
    t[0].node.walk.skip = uint32_t(t.size());
    sum_children(t, 0, float(root_side * root_side));
  }
  return t;
}

/// A box around the active groups in each cell (bounds on everything judge() reads of them);
/// a cell with no active group gets an empty box with neither criterion.
std::vector<ImportBox> cell_boxes(const Octree& tree, const std::vector<uint32_t>& cells, const GravityTargets& own,
                                  bool relative) {
  const auto& nodes = tree.nodes();
  std::vector<ImportBox> boxes(cells.size(), ImportBox{{HUGE_VALF, HUGE_VALF, HUGE_VALF},
                                                       {-HUGE_VALF, -HUGE_VALF, -HUGE_VALF}, 0, HUGE_VALF, HUGE_VALF, 0, 0});
  for (size_t gg = 0, c = 0; gg < own.geometry.size(); ++gg) {
    while (nodes[cells[c]].walk.skip <= own.node[gg]) ++c;
    const GroupGeometry& g = own.geometry[gg];
    ImportBox& b = boxes[c];
    const bool rel = relative && g.amin > 0;
    for (int d = 0; d < 3; ++d) {
      b.lo[d] = std::min(b.lo[d], g.lo[d]);
      b.hi[d] = std::max(b.hi[d], g.hi[d]);
    }
    b.hmax = std::max(b.hmax, g.hmax);
    b.hmin = std::min(b.hmin, g.hmin);
    if (rel) b.amin = std::min(b.amin, g.amin);
    b.geometric |= uint8_t(!rel);
    b.relative |= uint8_t(rel);
  }
  return boxes;
}

/// (top leaf, cell) for every other process's top leaf that a cell's box does not close:
/// every leaf that one of its groups opens, since the test is conservative. Sorted by the
/// leaf's process and node, then by cell.
std::vector<std::pair<uint32_t, uint32_t>> leaves_boxes_open(const std::vector<TopNode>& top,
                                                             const std::vector<ImportBox>& boxes, int me, float theta2,
                                                             float GoverAlpha, const Periodic& per) {
  std::vector<std::pair<uint32_t, uint32_t>> opened;
  const uint32_t n_top = uint32_t(top.size());
  for (uint32_t c = 0; c < uint32_t(boxes.size()); ++c) {
    if (!boxes[c].geometric && !boxes[c].relative) continue;  // no active group
    for (uint32_t i = 0; i < n_top;) {
      const WalkNode& w = top[i].node.walk;
      if (top[i].owner == me || closed_for_box(w, boxes[c], theta2, GoverAlpha, per)) {
        i = w.skip;
        continue;
      }
      if (w.leaf) opened.emplace_back(i, c);
      i = w.leaf ? w.skip : i + 1;
    }
  }
  std::sort(opened.begin(), opened.end(), [&](const auto& a, const auto& b) {
    const TopNode &x = top[a.first], &y = top[b.first];
    if (x.owner != y.owner) return x.owner < y.owner;
    if (x.owner_node != y.owner_node) return x.owner_node < y.owner_node;
    return a.second < b.second;
  });
  return opened;
}

constexpr size_t box_words = sizeof(ImportBox) / sizeof(uint32_t);
static_assert(sizeof(ImportBox) % sizeof(uint32_t) == 0, "a box is whole words");

/// To each process, for each box that asks it anything (in the cells' order), the box and
/// the nodes of the leaves it asks for, in one message of words: [box][count][nodes...].
std::vector<std::vector<uint32_t>> leaf_requests(const std::vector<TopNode>& top, const std::vector<ImportBox>& boxes,
                                                 const std::vector<std::pair<uint32_t, uint32_t>>& opened, int R) {
  std::vector<std::vector<uint32_t>> requests_to(static_cast<size_t>(R));
  std::vector<std::tuple<int, uint32_t, uint32_t>> by_box;  // (owner, cell, node)
  for (const auto& [i, c] : opened) by_box.emplace_back(top[i].owner, c, top[i].owner_node);
  std::sort(by_box.begin(), by_box.end());
  for (size_t e = 0; e < by_box.size();) {
    const auto [r, cell, node] = by_box[e];
    std::vector<uint32_t>& out = requests_to[size_t(r)];
    const size_t at = out.size();
    out.resize(at + box_words + 1);
    std::memcpy(out.data() + at, &boxes[cell], sizeof(ImportBox));
    for (; e < by_box.size() && std::get<0>(by_box[e]) == r && std::get<1>(by_box[e]) == cell; ++e)
      out.push_back(std::get<2>(by_box[e]));
    out[at + box_words] = uint32_t(out.size() - at - box_words - 1);
  }
  return requests_to;
}

/// What this process sends back: for each other process in rank order, the part of the
/// subtrees it asked for that its boxes can open.
struct TreeExport {
  std::vector<ImportedNode> nodes;
  std::vector<ImportedParticle> particles;
  std::vector<size_t> nodes_to, particles_to;  ///< by process
};

/// The answer to the requests `asked` (requests_from[r] words from process r).
TreeExport answer_requests(const Octree& tree, const std::vector<uint32_t>& asked,
                           const std::vector<size_t>& requests_from, float theta2, float GoverAlpha,
                           const Periodic& per) {
  const size_t R = requests_from.size();
  struct Task {
    uint32_t node;                 // a top leaf of this process, in its tree
    std::vector<ImportBox> boxes;  // the asking process's boxes that ask for it
    std::vector<uint32_t> opened;
  };
  std::vector<Task> tasks;
  std::vector<size_t> tasks_of(R + 1, 0);
  for (size_t r = 0, at = 0; r < R; at += requests_from[r], ++r) {
    std::vector<std::pair<uint32_t, ImportBox>> pairs;  // (node, box)
    for (size_t w = at; w < at + requests_from[r];) {
      ImportBox box;
      std::memcpy(&box, asked.data() + w, sizeof(ImportBox));
      const uint32_t count = asked[w + box_words];
      for (uint32_t k = 0; k < count; ++k) pairs.emplace_back(asked[w + box_words + 1 + k], box);
      w += box_words + 1 + count;
    }
    std::stable_sort(pairs.begin(), pairs.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    for (size_t a = 0; a < pairs.size();) {
      Task& t = tasks.emplace_back();
      t.node = pairs[a].first;
      for (; a < pairs.size() && pairs[a].first == t.node; ++a) t.boxes.push_back(pairs[a].second);
    }
    tasks_of[r + 1] = tasks.size();
  }
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t k = 0; k < tasks.size(); ++k)
    tasks[k].opened = nodes_opened(tree, tasks[k].node, tasks[k].boxes.data(), tasks[k].boxes.size(), theta2,
                                   GoverAlpha, per);
  // Every import counted before any is written, so that the arrays are made once at their
  // size: grown for each process in turn, they were copied into fresh pages R - 1 times.
  TreeExport out;
  std::vector<TreeImport> imports(R);
  out.nodes_to.assign(R, 0);
  out.particles_to.assign(R, 0);
  for (size_t r = 0; r < R; ++r) {
    std::vector<uint32_t> roots, opened;
    for (size_t k = tasks_of[r]; k < tasks_of[r + 1]; ++k) {
      roots.push_back(tasks[k].node);
      opened.insert(opened.end(), tasks[k].opened.begin(), tasks[k].opened.end());
    }
    if (roots.empty()) continue;
    imports[r] = tree_import(tree, roots, opened);
    out.nodes_to[r] = imports[r].nodes.size();
    out.particles_to[r] = imports[r].particles;
  }
  std::vector<Task>().swap(tasks);
  out.nodes.reserve(std::accumulate(out.nodes_to.begin(), out.nodes_to.end(), size_t(0)));
  out.particles.reserve(std::accumulate(out.particles_to.begin(), out.particles_to.end(), size_t(0)));
  for (const TreeImport& im : imports) write_import(tree, im, out.nodes, out.particles);
  return out;
}

/// Where each opened top leaf's subtree starts in what its process sent (UINT32_MAX for the
/// leaves no box opened): the subtrees come in the order of the requests' nodes, each ending
/// at its root's skip.
std::vector<uint32_t> import_roots(const std::vector<TopNode>& top,
                                   const std::vector<std::pair<uint32_t, uint32_t>>& opened,
                                   const std::vector<ImportedTree>& remote) {
  std::vector<uint32_t> root(top.size(), UINT32_MAX);
  std::vector<uint32_t> at(remote.size(), 0);
  for (size_t k = 0; k < opened.size(); ++k) {
    const uint32_t i = opened[k].first;
    if (k > 0 && opened[k - 1].first == i) continue;  // the same leaf for another cell
    const ImportedTree& t = remote[size_t(top[i].owner)];
    uint32_t& pos = at[size_t(top[i].owner)];
    if (pos >= t.size()) throw std::logic_error("Gravity::compute: another process sent fewer subtrees than asked");
    root[i] = pos;
    pos = t.nodes[pos].walk.skip;
  }
  for (size_t r = 0; r < remote.size(); ++r)
    if (at[r] != remote[r].size()) throw std::logic_error("Gravity::compute: another process sent more than was asked");
  return root;
}

}  // namespace

GravityStats Gravity::compute(ParticleStore& p, const Octree& tree, const std::vector<uint32_t>& active,
                              bool use_old_acc, const ProcessGroup& processes) {
  if (processes.size() == 1) return compute(p, tree, active, use_old_acc);
  const auto t0 = std::chrono::steady_clock::now();
  const int R = processes.size(), me = processes.rank();
  GravityTargets own = groups_of(p, tree, active);
  const size_t n_groups = own.geometry.size();
  const bool relative = params_.opening == OpeningCriterion::relative && use_old_acc;
  const float theta2 = float(params_.theta * params_.theta);
  const float GoverAlpha = float(params_.G / params_.force_tolerance);
  float alpha = 0;
  const Periodic per = short_range(pm_, box_, params_.pm_cutoff, alpha);
  const auto& nodes = tree.nodes();

  // 1. Every process's top leaves to every process, and the top tree over them.
  double cpu_start = process_cpu_seconds();
  const std::vector<TopLeaf> mine = top_leaves(tree, me);
  double exchange_cpu = process_cpu_seconds() - cpu_start;
  std::vector<TopLeaf> all_leaves = processes.all_gather(mine);
  cpu_start = process_cpu_seconds();
  const std::vector<TopNode> top = top_tree(std::move(all_leaves));
  const uint32_t n_top = uint32_t(top.size());

  // 2. The groups in each cell of this tree (a node of at most 1/64 of its particles, and at
  //    least a group), a box around them, and the other processes' top leaves that the box
  //    does not close, asked of their processes.
  const std::vector<uint32_t> cells =
      nodes.empty() ? std::vector<uint32_t>{} : tree.groups(std::max(params_.group_size, int(tree.size() / 64)));
  const std::vector<ImportBox> boxes = cell_boxes(tree, cells, own, relative);
  const auto opened_leaves = leaves_boxes_open(top, boxes, me, theta2, GoverAlpha, per);
  const std::vector<std::vector<uint32_t>> requests_to = leaf_requests(top, boxes, opened_leaves, R);
  uint64_t request_bytes = 0;
  for (const auto& words : requests_to) request_bytes += words.size() * sizeof(uint32_t);
  exchange_cpu += process_cpu_seconds() - cpu_start;
  std::vector<size_t> requests_from;
  const std::vector<uint32_t> asked = processes.all_to_all(requests_to, &requests_from);

  // 3. The answers both ways: what the others asked of this process's subtrees, and what
  //    they sent of theirs.
  cpu_start = process_cpu_seconds();
  TreeExport out = answer_requests(tree, asked, requests_from, theta2, GoverAlpha, per);
  exchange_cpu += process_cpu_seconds() - cpu_start;
  std::vector<size_t> nodes_from, particles_from;
  const std::vector<ImportedNode> imported_nodes = processes.all_to_all(out.nodes, out.nodes_to, &nodes_from);
  const std::vector<ImportedParticle> imported_particles =
      processes.all_to_all(out.particles, out.particles_to, &particles_from);
  const uint64_t bytes = mine.size() * sizeof(TopLeaf) * uint64_t(R - 1) + request_bytes +
                         out.nodes.size() * sizeof(ImportedNode) + out.particles.size() * sizeof(ImportedParticle);
  out = TreeExport{};
  std::vector<ImportedTree> remote(static_cast<size_t>(R));
  for (size_t r = 0, node_at = 0, particle_at = 0; r < size_t(R);
       node_at += nodes_from[r], particle_at += particles_from[r], ++r)
    remote[r] = ImportedTree{imported_nodes.data() + node_at, uint32_t(nodes_from[r]),
                             imported_particles.data() + particle_at};
  const std::vector<uint32_t> import_root = import_roots(top, opened_leaves, remote);

  // 4. Every group walks the top tree as the one tree; where it opens a top leaf, it walks
  //    the leaf's subtree, in its own tree or in what the leaf's process sent.
  const OwnTree whole{tree};
  GravityStats s = sum_groups(p, tree, own, [&](const GroupGeometry& g, Lists& L) {
    const bool rel = relative && g.amin > 0;
    bool complete = true;
    for (uint32_t i = 0; i < n_top;) {
      const ImportedNode& nd = top[i].node;
      const WalkNode& w = nd.walk;
      const Verdict v = judge(w, g, theta2, GoverAlpha, rel, per);
      if (v.beyond_cutoff) {
        i = w.skip;
        continue;
      }
      if (v.accept) {
        push_node(nd, w, v.newtonian, g, per, L);
        i = w.skip;
        continue;
      }
      if (!w.leaf) {
        ++i;
        continue;
      }
      const uint32_t at = top[i].owner_node;
      if (top[i].owner == me) {
        complete &= build_lists(whole, at, nodes[at].walk.skip, g, params_, rel, per, L);
      } else {
        const ImportedTree& t = remote[size_t(top[i].owner)];
        const uint32_t root = import_root[i];
        complete &= root != UINT32_MAX && build_lists(t, root, t.nodes[root].walk.skip, g, params_, rel, per, L);
      }
      i = w.skip;
    }
    return complete;
  });
  s.active = active.size();
  cost_.assign(p.size(), 0);
  for (size_t gg = 0; gg < n_groups; ++gg)
    for (uint32_t t = own.begin[gg]; t < own.begin[gg + 1]; ++t) cost_[tree.order()[own.targets[t]]] = own.list_length[gg];
  add_long_range(p, active, processes);
  s.imported_particles = imported_particles.size();
  s.bytes_sent = bytes;
  s.exchange_cpu_seconds = exchange_cpu;
  s.build_seconds = build_seconds_;
  s.walk_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace protogal
