#include "gas_halo.hpp"

#include <algorithm>

namespace protogal {

namespace {

/// What an SPH pass reads of a gas particle (of this process or, sent, another's).
struct GhostRecord {
  uint32_t index;  ///< on its owner
  uint32_t unused;
  double pos[3], mass, v[3];
  double u, rho, h, omega, divergence, curl;
};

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
  g.omega = state.omega[j];
  g.divergence = p.velocity_divergence[j];
  g.curl = p.velocity_curl[j];
  return g;
}

/// The halo's store holds what the SPH passes read and write and no more: types, masses,
/// positions, accelerations and the gas arrays they set. No ids, velocities (the state has
/// the predicted ones), potentials, bins or u: 50 bytes a particle less than a whole store.
void size_for_sph(ParticleStore& s, size_t n) {
  s = ParticleStore{};
  s.type.assign(n, type_gas);
  s.mass.resize(n);
  s.pos.resize(n);
  s.acc.assign(n, Vec3::Zero());
  for (auto* a : {&s.density, &s.smoothing_length, &s.grad_h_omega, &s.internal_energy_rate, &s.velocity_divergence,
                  &s.velocity_curl, &s.signal_velocity})
    a->assign(n, 0.0);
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
  const size_t ng = p.count(type_gas);
  state.resize(ng);  // the ghosts of the last halo off
  const int R = processes.size(), me = processes.rank();
  std::vector<double> support(ng);
  for (size_t i = 0; i < ng; ++i) support[i] = CubicSplineKernel::support * state.h[i];
  own_tree.set_sph_support(support, ng);

  std::vector<size_t> counts;
  const std::vector<GasTargetBox> boxes = processes.all_gather(mine, &counts);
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
  sent_.assign(size_t(R), {});
  for (size_t b = 0; b < boxes.size(); ++b) {
    auto& list = sent_[size_t(box_rank[b])];
    list.insert(list.end(), near[b].begin(), near[b].end());
  }
  std::vector<std::vector<GhostRecord>> out(static_cast<size_t>(R));
  for (int r = 0; r < R; ++r) {
    auto& list = sent_[size_t(r)];
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    for (uint32_t j : list) out[size_t(r)].push_back(ghost_record(p, state, j));
    bytes_sent_ += list.size() * sizeof(GhostRecord);
  }
  std::vector<size_t> from;
  const std::vector<GhostRecord> got = processes.all_to_all(out, &from);

  own_ = ng;
  const size_t n = ng + got.size();
  size_for_sph(store, n);
  state.reserve(n);  // the ghosts appended without doubling the arrays of the own gas
  state.resize(n);
  for (uint32_t i = 0; i < ng; ++i) {
    store.mass[i] = p.mass[i];
    store.pos[i] = p.pos[i];
    store.velocity_divergence[i] = p.velocity_divergence[i];  // the Balsara switch reads them
    store.velocity_curl[i] = p.velocity_curl[i];
  }
  ghost_index_.resize(got.size());
  ghost_owner_.resize(got.size());
  size_t k = 0;
  for (int r = 0; r < R; ++r)
    for (size_t c = 0; c < from[size_t(r)]; ++c, ++k) {
      const GhostRecord& g = got[k];
      const size_t i = ng + k;
      store.mass[i] = g.mass;
      store.pos[i] = Vec3(g.pos[0], g.pos[1], g.pos[2]);
      store.velocity_divergence[i] = g.divergence;
      store.velocity_curl[i] = g.curl;
      state.v[i] = Vec3(g.v[0], g.v[1], g.v[2]);
      state.u[i] = g.u;
      state.rho[i] = g.rho;
      state.h[i] = g.h;
      state.omega[i] = g.omega;
      ghost_index_[k] = g.index;
      ghost_owner_[k] = r;
    }
  tree = Octree{};
  tree.set_period(own_tree.period());  // ghosts are found at their images near the targets, as own gas is
  if (n == 0) return;  // no gas here, nor any near this process's (absent) targets
  // Leaves as large as the own tree's: the same groups of targets, and fewer nodes than
  // leaves of 8.
  tree.build(store.pos, store.mass, std::vector<double>(n, 0.0), own_tree.leaf_size());
  std::vector<double> halo_support(n);
  for (size_t i = 0; i < n; ++i) halo_support[i] = CubicSplineKernel::support * state.h[i];
  tree.set_sph_support(halo_support, n);
}

void GasHalo::bins_of_ghosts(const std::vector<int8_t>& time_bin, const std::vector<int64_t>& step_end,
                             std::vector<int8_t>& halo_bin, std::vector<int64_t>& halo_end,
                             const ProcessGroup& processes) {
  std::vector<std::vector<BinRecord>> out(sent_.size());
  for (size_t r = 0; r < sent_.size(); ++r)
    for (uint32_t j : sent_[r]) out[r].push_back({step_end[j], time_bin[j]});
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
  std::vector<std::pair<uint32_t, int8_t>> mine;
  for (const WantedBin& w : processes.all_to_all(out)) mine.emplace_back(w.index, w.bin);
  return mine;
}

}  // namespace protogal
