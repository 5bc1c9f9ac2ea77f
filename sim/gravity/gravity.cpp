#include "gravity.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "error.hpp"
#include "softening.hpp"

namespace protogal {

void GravityParams::declare(Parameters& p) {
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
  p.declare({.section = "Gravity", .key = "group_size", .type = ParamType::integer, .default_value = "32",
             .doc = "particles per walk group (they share one interaction list)", .min = 1.0, .max = 4096.0});
  p.declare({.section = "Gravity", .key = "leaf_size", .type = ParamType::integer, .default_value = "8",
             .doc = "maximum particles in a tree leaf", .min = 1.0, .max = 1024.0});
  for (int t = 0; t < num_types; ++t)
    p.declare({.section = "Gravity", .key = "softening_type" + std::to_string(t), .type = ParamType::real,
               .default_value = "0", .unit = "internal length",
               .doc = "Plummer-equivalent softening of particle type " + std::to_string(t) +
                      " (spline support 2.8x this); must be > 0 for every type present",
               .min = 0.0});
}

GravityParams GravityParams::from(const Parameters& p, double G) {
  GravityParams g;
  g.G = G;
  g.theta = p.real("Gravity", "theta");
  g.opening = p.string("Gravity", "opening") == "relative" ? OpeningCriterion::relative
                                                            : OpeningCriterion::barnes_hut;
  g.force_tolerance = p.real("Gravity", "ErrTolForceAcc");
  g.group_size = static_cast<int>(p.integer("Gravity", "group_size"));
  g.leaf_size = static_cast<int>(p.integer("Gravity", "leaf_size"));
  for (int t = 0; t < num_types; ++t) g.softening[t] = p.real("Gravity", "softening_type" + std::to_string(t));
  return g;
}

std::vector<double> Gravity::softening_support(const ParticleStore& p) const {
  std::vector<double> h(p.size());
  for (size_t i = 0; i < p.size(); ++i)
    h[i] = kSplineSupportPerPlummer * params_.softening[p.softening_class[i]];
  return h;
}

void Gravity::check_softening(const ParticleStore& p) const {
  const auto counts = p.counts();
  for (int t = 0; t < num_types; ++t)
    if (counts[t] > 0 && !(params_.softening[t] > 0))
      throw InputError("Gravity:softening_type" + std::to_string(t) + " must be > 0: the initial conditions hold " +
                       std::to_string(counts[t]) + " particles of type " + std::to_string(t));
}

void Gravity::build_tree(const ParticleStore& p) {
  const auto t0 = std::chrono::steady_clock::now();
  tree_.build(p.pos, p.mass, softening_support(p), params_.leaf_size);
  build_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

namespace {

/// Interaction lists of one walk group, in single precision relative to the group centre.
struct Lists {
  // accepted nodes: position, mass, traceless quadrupole
  std::vector<float> nx, ny, nz, nm, q0, q1, q2, q3, q4, q5;
  // particles that are certainly outside every softening support
  std::vector<float> px, py, pz, pm;
  // particles that may be within a softening support (includes the group itself)
  std::vector<float> sx, sy, sz, sm, sh;
  std::vector<uint32_t> sk;  // their tree positions, to skip self-interaction

  void clear() {
    for (auto* v : {&nx, &ny, &nz, &nm, &q0, &q1, &q2, &q3, &q4, &q5, &px, &py, &pz, &pm, &sx, &sy, &sz, &sm, &sh})
      v->clear();
    sk.clear();
  }
};

inline double box_gap2(const double alo[3], const double ahi[3], const double blo[3], const double bhi[3]) {
  double s = 0;
  for (int d = 0; d < 3; ++d) {
    const double g = std::max({0.0, blo[d] - ahi[d], alo[d] - bhi[d]});
    s += g * g;
  }
  return s;
}

struct GroupGeometry {
  double lo[3], hi[3], c[3], ext[3];
  double hmax = 0;      // largest softening support among the group's targets
  double amin = 0;      // smallest |a_old| among targets (relative criterion)
};

void build_lists(const Octree& tree, const GroupGeometry& g, const GravityParams& prm, bool relative,
                 Lists& L) {
  const auto& nodes = tree.nodes();
  const auto& X = tree.x();
  const auto& Y = tree.y();
  const auto& Z = tree.z();
  const auto& M = tree.m();
  const auto& H = tree.softening();
  const double theta2 = prm.theta * prm.theta;
  const uint32_t nn = static_cast<uint32_t>(nodes.size());
  for (uint32_t i = 0; i < nn;) {
    const OctreeNode& nd = nodes[i];
    // Smallest distance from the group's box to the node's centre of mass.
    double r2 = 0;
    for (int d = 0; d < 3; ++d) {
      const double t = std::max(0.0, std::fabs(nd.com[d] - g.c[d]) - g.ext[d]);
      r2 += t * t;
    }
    const double hs = std::max(nd.max_softening, g.hmax);
    const bool newtonian = box_gap2(g.lo, g.hi, nd.lo, nd.hi) > hs * hs;
    const double l = 2 * nd.half_side;
    bool accept = false;
    if (newtonian && nd.end - nd.begin > 1) {
      if (relative)
        accept = l * l < r2 && prm.G * nd.mass * l * l <= prm.force_tolerance * g.amin * r2 * r2;
      else
        accept = l * l < theta2 * r2;
    }
    if (accept) {
      L.nx.push_back(float(nd.com[0] - g.c[0]));
      L.ny.push_back(float(nd.com[1] - g.c[1]));
      L.nz.push_back(float(nd.com[2] - g.c[2]));
      L.nm.push_back(float(nd.mass));
      L.q0.push_back(float(nd.quad[0])); L.q1.push_back(float(nd.quad[1])); L.q2.push_back(float(nd.quad[2]));
      L.q3.push_back(float(nd.quad[3])); L.q4.push_back(float(nd.quad[4])); L.q5.push_back(float(nd.quad[5]));
      i = nd.skip;
    } else if (nd.leaf) {
      for (uint32_t k = nd.begin; k < nd.end; ++k) {
        const float dx = float(X[k] - g.c[0]), dy = float(Y[k] - g.c[1]), dz = float(Z[k] - g.c[2]);
        if (newtonian) {
          L.px.push_back(dx); L.py.push_back(dy); L.pz.push_back(dz); L.pm.push_back(float(M[k]));
        } else {
          L.sx.push_back(dx); L.sy.push_back(dy); L.sz.push_back(dz); L.sm.push_back(float(M[k]));
          L.sh.push_back(float(H[k])); L.sk.push_back(k);
        }
      }
      i = nd.skip;
    } else {
      ++i;
    }
  }
}

/// Sums the lists for one target at (x, y, z) relative to the group centre (G = 1).
void sum_lists(const Lists& L, float x, float y, float z, float h_self, uint32_t self, double out[4]) {
  float ax = 0, ay = 0, az = 0, phi = 0;
  const size_t nn = L.nx.size();
  const float *nx = L.nx.data(), *ny = L.ny.data(), *nz = L.nz.data(), *nm = L.nm.data();
  const float *q0 = L.q0.data(), *q1 = L.q1.data(), *q2 = L.q2.data(), *q3 = L.q3.data(), *q4 = L.q4.data(),
              *q5 = L.q5.data();
#pragma omp simd reduction(+ : ax, ay, az, phi)
  for (size_t k = 0; k < nn; ++k) {
    const float dx = x - nx[k], dy = y - ny[k], dz = z - nz[k];
    const float r2 = dx * dx + dy * dy + dz * dz;
    const float rinv = 1.0f / std::sqrt(r2);
    const float rinv2 = rinv * rinv;
    const float mr3 = nm[k] * rinv * rinv2;
    const float qx = q0[k] * dx + q1[k] * dy + q2[k] * dz;
    const float qy = q1[k] * dx + q3[k] * dy + q4[k] * dz;
    const float qz = q2[k] * dx + q4[k] * dy + q5[k] * dz;
    const float rqr = dx * qx + dy * qy + dz * qz;
    const float rinv5 = rinv * rinv2 * rinv2;
    const float fq = 2.5f * rqr * rinv5 * rinv2;
    phi -= nm[k] * rinv + 0.5f * rqr * rinv5;
    ax += -mr3 * dx + qx * rinv5 - fq * dx;
    ay += -mr3 * dy + qy * rinv5 - fq * dy;
    az += -mr3 * dz + qz * rinv5 - fq * dz;
  }
  const size_t np = L.px.size();
  const float *px = L.px.data(), *py = L.py.data(), *pz = L.pz.data(), *pm = L.pm.data();
#pragma omp simd reduction(+ : ax, ay, az, phi)
  for (size_t k = 0; k < np; ++k) {
    const float dx = x - px[k], dy = y - py[k], dz = z - pz[k];
    const float r2 = dx * dx + dy * dy + dz * dz;
    const float rinv = 1.0f / std::sqrt(r2);
    const float mr = pm[k] * rinv;
    const float mr3 = mr * rinv * rinv;
    phi -= mr;
    ax -= mr3 * dx;
    ay -= mr3 * dy;
    az -= mr3 * dz;
  }
  const size_t ns = L.sx.size();
  for (size_t k = 0; k < ns; ++k) {
    if (L.sk[k] == self) continue;
    const float dx = x - L.sx[k], dy = y - L.sy[k], dz = z - L.sz[k];
    const float r2 = dx * dx + dy * dy + dz * dz;
    float f;
    const float p = spline_potential_force(r2, std::max(h_self, L.sh[k]), f);
    phi += L.sm[k] * p;
    ax -= L.sm[k] * f * dx;
    ay -= L.sm[k] * f * dy;
    az -= L.sm[k] * f * dz;
  }
  out[0] = ax; out[1] = ay; out[2] = az; out[3] = phi;
}

}  // namespace

GravityStats Gravity::compute(ParticleStore& p, const std::vector<uint32_t>& active, bool use_old_acc) {
  const auto t0 = std::chrono::steady_clock::now();
  const size_t n = p.size();
  const auto& order = tree_.order();
  if (tree_.size() != n) throw std::logic_error("Gravity::compute: tree is stale");

  // Active flags and old accelerations in tree order.
  std::vector<uint8_t> is_active(n, 0);
  std::vector<uint32_t> tree_pos_of(n);
  for (size_t k = 0; k < n; ++k) tree_pos_of[order[k]] = static_cast<uint32_t>(k);
  for (uint32_t i : active) is_active[tree_pos_of[i]] = 1;

  const auto& nodes = tree_.nodes();
  std::vector<uint32_t> groups;
  for (uint32_t gi : tree_.groups(params_.group_size)) {
    const auto& nd = nodes[gi];
    for (uint32_t k = nd.begin; k < nd.end; ++k)
      if (is_active[k]) { groups.push_back(gi); break; }
  }
  const bool relative = params_.opening == OpeningCriterion::relative && use_old_acc;
  const double G = params_.G;

  uint64_t node_int = 0, part_int = 0;
#pragma omp parallel reduction(+ : node_int, part_int)
  {
    Lists L;
    std::vector<uint32_t> targets;
#pragma omp for schedule(dynamic, 4)
    for (size_t gg = 0; gg < groups.size(); ++gg) {
      const OctreeNode& nd = nodes[groups[gg]];
      targets.clear();
      GroupGeometry g;
      for (int d = 0; d < 3; ++d) { g.lo[d] = HUGE_VAL; g.hi[d] = -HUGE_VAL; }
      g.amin = HUGE_VAL;
      for (uint32_t k = nd.begin; k < nd.end; ++k) {
        if (!is_active[k]) continue;
        targets.push_back(k);
        const double q[3] = {tree_.x()[k], tree_.y()[k], tree_.z()[k]};
        for (int d = 0; d < 3; ++d) { g.lo[d] = std::min(g.lo[d], q[d]); g.hi[d] = std::max(g.hi[d], q[d]); }
        g.hmax = std::max(g.hmax, tree_.softening()[k]);
        g.amin = std::min(g.amin, p.acc[order[k]].norm());
      }
      for (int d = 0; d < 3; ++d) { g.c[d] = 0.5 * (g.lo[d] + g.hi[d]); g.ext[d] = 0.5 * (g.hi[d] - g.lo[d]); }
      L.clear();
      build_lists(tree_, g, params_, relative && g.amin > 0, L);
      for (uint32_t k : targets) {
        double out[4];
        sum_lists(L, float(tree_.x()[k] - g.c[0]), float(tree_.y()[k] - g.c[1]), float(tree_.z()[k] - g.c[2]),
                  float(tree_.softening()[k]), k, out);
        const uint32_t i = order[k];
        p.acc[i] = Vec3(G * out[0], G * out[1], G * out[2]);
        p.pot[i] = G * out[3];
      }
      node_int += L.nx.size() * targets.size();
      part_int += (L.px.size() + L.sx.size()) * targets.size() - targets.size();
    }
  }
  GravityStats s;
  s.node_interactions = node_int;
  s.particle_interactions = part_int;
  s.active = active.size();
  s.build_seconds = build_seconds_;
  s.walk_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

void gravity_direct(const std::vector<Vec3>& pos, const std::vector<double>& mass,
                    const std::vector<double>& support, double G,
                    const std::vector<uint32_t>& targets, std::vector<Vec3>& acc,
                    std::vector<double>& pot) {
  const size_t n = pos.size();
  acc.resize(n);
  pot.resize(n);
#pragma omp parallel for schedule(dynamic, 16)
  for (size_t t = 0; t < targets.size(); ++t) {
    const uint32_t i = targets[t];
    Vec3 a = Vec3::Zero();
    double phi = 0;
    for (size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const Vec3 d = pos[i] - pos[j];
      double f;
      const double pj = spline_potential_force(d.squaredNorm(), std::max(support[i], support[j]), f);
      phi += mass[j] * pj;
      a -= mass[j] * f * d;
    }
    acc[i] = G * a;
    pot[i] = G * phi;
  }
}

}  // namespace protogal
