#include "gas_halo.hpp"

#include <algorithm>
#include <numeric>

#include "clock.hpp"
#include "periodic.hpp"

namespace protogal {

namespace {

/// What an SPH pass reads of a gas particle (of this process or, sent, another's).
struct GhostRecord {
  uint32_t index;  ///< on its owner
  uint32_t unused;
  double pos[3], mass, v[3];
  double u, rho, h, omega, divergence, curl;
};
static_assert(sizeof(GhostRecord) == 112, "tests/mpi_gas.sh counts the halo's bytes with it");

GhostRecord ghost_record(const ParticleStore& p, const SphState& state, uint32_t j) {
  GhostRecord g{};
  g.index = j;
  for (int d = 0; d < 3; ++d) {
    g.pos[d] = p.pos[j][d];
    g.v[d] = state.v[j][d];
  }
  g.mass = p.mass[j];
  g.u = state.u[j];
  g.rho = state.rho[j];
  g.h = state.h[j];
  g.omega = p.grad_h_omega[j];
  g.divergence = p.velocity_divergence[j];
  g.curl = p.velocity_curl[j];
  return g;
}

/// Where a process's gas lies and how far its kernels reach: its tree's root box (every
/// particle inside it) and the largest support of its gas. The root is the first node any
/// SPH walk over that tree tests, so a box that fails the root's test finds none of its gas.
struct GasExtent {
  double lo[3], hi[3];
  double support;
  uint8_t has_gas;
};

GasExtent gas_extent(const Octree& tree) {
  GasExtent e{{0, 0, 0}, {0, 0, 0}, 0, 0};
  if (tree.nodes().empty() || !tree.nodes()[0].walk.has_sph) return e;
  const OctreeNode& root = tree.nodes()[0];
  for (int d = 0; d < 3; ++d) {
    e.lo[d] = root.walk.lo[d];
    e.hi[d] = root.walk.hi[d];
  }
  e.support = root.max_sph_support;
  e.has_gas = 1;
  return e;
}

/// Whether the walks over another process's tree (of gas in `e`) for box `b` can find any of
/// its gas: the walk's first test, made on its root, in both its direct and (with a period)
/// nearest-image forms and on the root widened by 10^-9 of the coordinates, so that it errs
/// only towards true: a box it refuses would have found nothing.
bool box_may_reach(const GasTargetBox& b, const GasExtent& e, bool symmetric, double period) {
  if (!e.has_gas) return false;
  double scale = period;
  for (int d = 0; d < 3; ++d)
    scale = std::max({scale, std::fabs(b.lo[d]), std::fabs(b.hi[d]), std::fabs(e.lo[d]), std::fabs(e.hi[d])});
  const double slack = 1e-9 * scale;
  double gap2 = 0;
  for (int d = 0; d < 3; ++d) {
    const double lo = e.lo[d] - slack, hi = e.hi[d] + slack;
    double g = std::max({0.0, lo - b.hi[d], b.lo[d] - hi});
    if (period > 0) {
      const double across = std::fabs(nearest_image(0.5 * (lo + hi) - 0.5 * (b.lo[d] + b.hi[d]), period)) -
                            0.5 * (hi - lo) - 0.5 * (b.hi[d] - b.lo[d]);
      g = std::min(g, std::max(0.0, across));
    }
    gap2 += g * g;
  }
  const double reach = symmetric ? std::max(b.radius, e.support) : b.radius;
  return gap2 < reach * reach;
}

struct BinRecord {
  int64_t step_end;
  int8_t bin;
};

struct WantedBin {
  uint32_t index;
  int8_t bin;
};

}  // namespace

void GasHalo::exchange(const ParticleStore& p, SphState& state, Octree& own_tree,
                       const std::vector<GasTargetBox>& mine, bool symmetric, const ProcessGroup& processes) {
  double cpu_start = process_cpu_seconds();
  const size_t ng = p.count(type_gas);
  state.resize(ng);  // the ghosts of the last halo off
  const int R = processes.size(), me = processes.rank();
  std::vector<double> support(ng);
  for (size_t i = 0; i < ng; ++i) support[i] = CubicSplineKernel::support * state.h[i];
  own_tree.set_sph_support(support, ng);

  // Each box goes only to the processes whose gas it may reach: sent to every other, the
  // boxes' bytes and the walks they start grew as R - 1 (docs/scaling.md, the SPH halo).
  const std::vector<GasExtent> extents = processes.all_gather(std::vector<GasExtent>{gas_extent(own_tree)});
  std::vector<std::vector<GasTargetBox>> boxes_to(static_cast<size_t>(R));
  for (int r = 0; r < R; ++r)
    if (r != me)
      for (const GasTargetBox& b : mine)
        if (box_may_reach(b, extents[size_t(r)], symmetric, own_tree.period())) boxes_to[size_t(r)].push_back(b);
  counts_.bytes_sent += sizeof(GasExtent) * uint64_t(R - 1);
  for (const auto& list : boxes_to) counts_.bytes_sent += list.size() * sizeof(GasTargetBox);
  counts_.exchange_cpu_seconds += process_cpu_seconds() - cpu_start;
  std::vector<size_t> counts;
  const std::vector<GasTargetBox> boxes = processes.all_to_all(boxes_to, &counts);
  cpu_start = process_cpu_seconds();
  std::vector<int> box_rank;
  for (int r = 0; r < R; ++r) box_rank.insert(box_rank.end(), counts[size_t(r)], r);
  // Each other process's box: this process's gas within its radius (or its own support).
  std::vector<std::vector<uint32_t>> near(boxes.size());
  const auto& order = own_tree.order();
#pragma omp parallel for schedule(dynamic, 4)
  for (size_t b = 0; b < boxes.size(); ++b) {
    if (box_rank[b] == me) continue;
    const GasTargetBox& box = boxes[b];
    own_tree.for_each_sph_near_box(box.lo, box.hi, box.radius, symmetric, [&](uint32_t k, double x, double y, double z) {
      const uint32_t j = order[k];
      const double c[3] = {x, y, z};
      double gap2 = 0;
      for (int d = 0; d < 3; ++d) {
        const double g = std::max({0.0, box.lo[d] - c[d], c[d] - box.hi[d]});
        gap2 += g * g;
      }
      const double reach = symmetric ? std::max(box.radius, support[j]) : box.radius;
      if (gap2 < reach * reach) near[b].push_back(j);
    });
  }
  sent_.resize(size_t(R));
  for (auto& list : sent_) list.clear();
  for (size_t b = 0; b < boxes.size(); ++b) {
    auto& list = sent_[size_t(box_rank[b])];
    list.insert(list.end(), near[b].begin(), near[b].end());
  }
  // The records in one array by destination, made at their final size: no array of them
  // grows or is packed again on its way out.
  std::vector<size_t> send_counts(static_cast<size_t>(R), 0);
  for (int r = 0; r < R; ++r) {
    auto& list = sent_[size_t(r)];
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    send_counts[size_t(r)] = list.size();
  }
  std::vector<GhostRecord> out;
  out.reserve(std::accumulate(send_counts.begin(), send_counts.end(), size_t(0)));
  for (const auto& list : sent_)
    for (uint32_t j : list) out.push_back(ghost_record(p, state, j));
  counts_.bytes_sent += out.size() * sizeof(GhostRecord);
  counts_.exchange_cpu_seconds += process_cpu_seconds() - cpu_start;
  std::vector<size_t> from;
  const std::vector<GhostRecord> got = processes.all_to_all(out, send_counts, &from);
  std::vector<GhostRecord>().swap(out);
  counts_.ghosts_received += got.size();
  cpu_start = process_cpu_seconds();

  own_ = ng;
  const size_t n_ghosts = got.size(), n = ng + n_ghosts;
  // The ghosts appended without doubling the arrays of the own gas, with room for half as
  // many again: their number changes from one exchange to the next, and each time it
  // outgrew the room every array of the own gas was copied.
  if (n > state.rho.capacity()) state.reserve(n + n_ghosts / 2);
  state.resize(n);
  std::vector<Vec3>& pos = ghost_pos_;
  std::vector<double>& mass = ghost_mass_;
  pos.resize(n_ghosts);
  mass.resize(n_ghosts);
  divergence.resize(n_ghosts);
  curl.resize(n_ghosts);
  omega.resize(n_ghosts);
  ghost_index_.resize(n_ghosts);
  ghost_owner_.resize(n_ghosts);
  size_t k = 0;
  for (int r = 0; r < R; ++r)
    for (size_t c = 0; c < from[size_t(r)]; ++c, ++k) {
      const GhostRecord& g = got[k];
      const size_t i = ng + k;
      pos[k] = Vec3(g.pos[0], g.pos[1], g.pos[2]);
      mass[k] = g.mass;
      divergence[k] = g.divergence;
      curl[k] = g.curl;
      state.v[i] = Vec3(g.v[0], g.v[1], g.v[2]);
      state.u[i] = g.u;
      state.rho[i] = g.rho;
      state.h[i] = g.h;
      omega[k] = g.omega;
      ghost_index_[k] = g.index;
      ghost_owner_[k] = r;
    }
  // Made afresh at each exchange: rebuilt in the last exchange's arrays it held 10 MB more a
  // process at the peak of the 10^7 sphere on 2 processes.
  tree = Octree{};
  tree.set_period(own_tree.period());  // ghosts are found at their images near the targets, as own gas is
  if (n_ghosts > 0) {
    // Leaves as large as the own tree's; the tree reads the positions and masses kept here.
    tree.build(pos, mass, std::vector<double>(n_ghosts, 0.0), own_tree.leaf_size());
    std::vector<double> ghost_support(n_ghosts);
    for (size_t g = 0; g < n_ghosts; ++g) ghost_support[g] = CubicSplineKernel::support * state.h[ng + g];
    tree.set_sph_support(ghost_support, n_ghosts);
  }
  counts_.exchange_cpu_seconds += process_cpu_seconds() - cpu_start;
}

void GasHalo::bins_of_ghosts(const std::vector<int8_t>& time_bin, const std::vector<int64_t>& step_end,
                             std::vector<int8_t>& halo_bin, std::vector<int64_t>& halo_end,
                             const ProcessGroup& processes) {
  std::vector<std::vector<BinRecord>> out(sent_.size());
  for (size_t r = 0; r < sent_.size(); ++r)
    for (uint32_t j : sent_[r]) out[r].push_back({step_end[j], time_bin[j]});
  for (const auto& list : out) counts_.bytes_sent += list.size() * sizeof(BinRecord);
  const std::vector<BinRecord> got = processes.all_to_all(out);
  halo_bin.assign(time_bin.begin(), time_bin.begin() + long(own_));
  halo_end.assign(step_end.begin(), step_end.begin() + long(own_));
  for (const BinRecord& b : got) {
    halo_bin.push_back(b.bin);
    halo_end.push_back(b.step_end);
  }
}

std::vector<std::pair<uint32_t, int8_t>> GasHalo::to_owners(const std::vector<std::pair<uint32_t, int8_t>>& wanted,
                                                             const ProcessGroup& processes) {
  std::vector<std::vector<WantedBin>> out(size_t(processes.size()));
  for (const auto& [h, bin] : wanted)
    out[size_t(ghost_owner_[h - own_])].push_back({ghost_index_[h - own_], bin});
  counts_.bytes_sent += wanted.size() * sizeof(WantedBin);
  std::vector<std::pair<uint32_t, int8_t>> mine;
  for (const WantedBin& w : processes.all_to_all(out)) mine.emplace_back(w.index, w.bin);
  return mine;
}

}  // namespace protogal
