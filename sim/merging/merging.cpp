#include "merging.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>

#include "periodic.hpp"

namespace protogal {

void MergingParams::declare(Parameters& p) {
  p.declare({.section = "Merging", .key = "enabled", .type = ParamType::boolean, .default_value = "false",
             .doc = "merge gas particles in unresolved dense clumps (paper Sects. 4.3-4.4)"});
  p.declare({.section = "Merging", .key = "h_over_softening", .type = ParamType::real, .default_value = "1",
             .doc = "eligible when the smoothing length h is below this times the gas softening", .min = 0.0});
  p.declare({.section = "Merging", .key = "density_min", .type = ParamType::real, .default_value = "0",
             .unit = "internal density", .doc = "eligible only above this density (0: no density condition)",
             .min = 0.0});
  p.declare({.section = "Merging", .key = "T_max", .type = ParamType::real, .default_value = "3e4", .unit = "K",
             .doc = "eligible only below this temperature (cold gas)", .min = 0.0});
  p.declare({.section = "Merging", .key = "max_mass_factor", .type = ParamType::real, .default_value = "4",
             .doc = "a merged particle has at most this times the initial gas particle mass", .min = 1.0});
  p.declare({.section = "Merging", .key = "heat_internal_kinetic", .type = ParamType::boolean, .default_value = "true",
             .doc = "the pair's relative kinetic energy becomes heat (false: it is lost, and logged)"});
}

MergingParams MergingParams::from(const Parameters& p) {
  MergingParams m;
  m.enabled = p.boolean("Merging", "enabled");
  m.h_over_softening = p.real("Merging", "h_over_softening");
  m.density_min = p.real("Merging", "density_min");
  m.T_max = p.real("Merging", "T_max");
  m.max_mass_factor = p.real("Merging", "max_mass_factor");
  m.heat_internal_kinetic = p.boolean("Merging", "heat_internal_kinetic");
  return m;
}

MergeRecord merge_pair(ParticleStore& p, uint32_t i, uint32_t j, bool heat, const Frame& frame, double box) {
  MergeRecord r;
  r.survivor = p.id[i];
  r.absorbed = p.id[j];
  r.survivor_mass = p.mass[i];
  r.absorbed_mass = p.mass[j];
  const double mi = p.mass[i], mj = p.mass[j], m = mi + mj;
  Vec3 xj = p.pos[j];
  if (box > 0)
    for (int d = 0; d < 3; ++d) xj[d] = p.pos[i][d] + nearest_image(p.pos[j][d] - p.pos[i][d], box);
  Vec3 x = (mi * p.pos[i] + mj * xj) / m;
  const Vec3 v = (mi * p.vel[i] + mj * p.vel[j]) / m;
  // Physical relative velocity; in comoving runs vel is w = a^2 dx/dt and the pair also
  // separates with the Hubble flow.
  const Vec3 dv = (p.vel[i] - p.vel[j]) / frame.a + (frame.a * frame.hubble) * (p.pos[i] - xj);
  r.kinetic_to_heat = 0.5 * mi * mj / m * dv.squaredNorm();
  r.spin_lost = (mi * (p.pos[i] - x).cross(p.vel[i] - v) + mj * (xj - x).cross(p.vel[j] - v)).norm();
  p.internal_energy[i] = (mi * p.internal_energy[i] + mj * p.internal_energy[j] + (heat ? r.kinetic_to_heat : 0)) / m;
  // Rates and accelerations as mass-weighted means, so the next kick conserves momentum;
  // the simulator recomputes both for the new configuration before using them.
  p.acc[i] = (mi * p.acc[i] + mj * p.acc[j]) / m;
  p.internal_energy_rate[i] = (mi * p.internal_energy_rate[i] + mj * p.internal_energy_rate[j]) / m;
  for (int d = 0; d < 3; ++d) x[d] = into_box(x[d], box);
  p.pos[i] = x;
  p.vel[i] = v;
  p.mass[i] = m;
  // The merged particle keeps the pair's density; h grows as m^(1/3) at that density.
  p.smoothing_length[i] = std::cbrt(std::pow(p.smoothing_length[i], 3) + std::pow(p.smoothing_length[j], 3));
  p.signal_velocity[i] = std::max(p.signal_velocity[i], p.signal_velocity[j]);
  return r;
}

bool may_merge(const ParticleStore& p, size_t i, const MergingParams& prm, const Frame& frame, double reference_mass,
               const std::function<double(double u)>& temperature) {
  return p.smoothing_length[i] < prm.h_over_softening * frame.softening[type_gas] && p.density[i] > prm.density_min &&
         p.mass[i] < prm.max_mass_factor * reference_mass && temperature(p.internal_energy[i]) < prm.T_max;
}

namespace {

/// The greedy pairing of merge_gas over the gas of `p` with eligible[i] set, of which this
/// process decides those with own[i] (all without `own`); see merge_candidates.
std::vector<MergeRecord> pair_greedily(ParticleStore& p, const Octree& tree, const std::vector<uint8_t>& eligible,
                                       const std::vector<uint8_t>* own, const MergingParams& prm, const Frame& frame,
                                       double reference_mass, const PairingRound* round, std::vector<uint8_t>& drop,
                                       std::vector<uint32_t>* proposer) {
  const size_t ng = eligible.size();
  drop.assign(p.size(), 0);
  const double m_max = prm.max_mass_factor * reference_mass;
  std::vector<uint32_t> order;
  for (uint32_t i = 0; i < ng; ++i)
    if (eligible[i]) order.push_back(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return p.smoothing_length[a] < p.smoothing_length[b]; });
  // On several processes: each candidate's place in the order, and by place those waiting
  // for it (one process never waits: everything before a candidate is decided by then).
  std::vector<uint32_t> place;
  std::vector<std::vector<uint32_t>> waiters;
  if (round) {
    place.assign(ng, UINT32_MAX);
    for (uint32_t k = 0; k < order.size(); ++k) place[order[k]] = k;
    waiters.resize(order.size());
  }
  // decided: paired, or its search found none; used: paired.
  std::vector<uint8_t> decided(ng, 0), used(ng, 0);
  const auto& torder = tree.order();
  std::vector<MergeRecord> records;
  std::vector<PairingUpdate> updates;
  // Candidates are taken in order, each once no undecided one before it could still change
  // its choice: its decision is then the one of the order, whatever was decided around it.
  // One that must wait is woken when what it waits for is decided (here, or on its process).
  std::priority_queue<uint32_t, std::vector<uint32_t>, std::greater<>> ready;  // places
  size_t own_undecided = 0;
  for (uint32_t k = 0; k < order.size(); ++k)
    if (!own || (*own)[order[k]]) {
      ready.push(k);
      ++own_undecided;
    }
  auto decide = [&](uint32_t x) {
    if (decided[x]) return;
    decided[x] = 1;
    if (!own || (*own)[x]) --own_undecided;
    if (waiters.empty()) return;
    for (uint32_t w : waiters[place[x]]) ready.push(w);
    std::vector<uint32_t>().swap(waiters[place[x]]);
  };
  size_t first_undecided = 0;  // place in the order: nothing before it is undecided
  for (bool done = false; !done;) {
    while (!ready.empty()) {
      const uint32_t k = ready.top();
      ready.pop();
      const uint32_t i = order[k];
      if (decided[i]) continue;
      while (first_undecided < k && decided[order[first_undecided]]) ++first_undecided;
      const double c[3] = {p.pos[i][0], p.pos[i][1], p.pos[i][2]};
      uint32_t best = UINT32_MAX;
      double best_r2 = HUGE_VAL;
      tree.for_each_sph_in_ball(c, 2 * p.smoothing_length[i], [&](uint32_t t, double r2, const double*) {
        const uint32_t j = torder[t];
        if (j == i || j >= ng || !eligible[j] || used[j] || p.mass[i] + p.mass[j] > m_max) return;
        if (r2 < best_r2 || (r2 == best_r2 && j < best)) {
          best_r2 = r2;
          best = j;
        }
      });
      // Used candidates stay used, so i's choice is its nearest unused one now unless an
      // undecided candidate before it (another process's, or one of this process's that
      // waits) could still take that one or i itself, or is that one. (Those within reach
      // of a particle are within 2h_i of it, h_i being the largest so far; the reach is
      // widened by rounding's margin.)
      if (round && first_undecided < k) {
        uint32_t blocker = best != UINT32_MAX && place[best] < k && !decided[best] ? best : UINT32_MAX;
        auto may_take = [&](uint32_t x) {
          const double at[3] = {p.pos[x][0], p.pos[x][1], p.pos[x][2]};
          tree.for_each_sph_in_ball(at, 2 * p.smoothing_length[i] * (1 + 1e-12), [&](uint32_t t, double r2, const double*) {
            const uint32_t q = torder[t];
            const double reach = 2 * p.smoothing_length[q] * (1 + 1e-12);
            if (blocker == UINT32_MAX && q != x && q < ng && eligible[q] && place[q] < k && !decided[q] &&
                r2 < reach * reach && p.mass[q] + p.mass[x] <= m_max)
              blocker = q;
          });
        };
        if (blocker == UINT32_MAX) may_take(i);
        if (blocker == UINT32_MAX && best != UINT32_MAX) may_take(best);
        if (blocker != UINT32_MAX) {
          waiters[place[blocker]].push_back(k);
          continue;
        }
      }
      if (round) updates.push_back({i, 0});
      if (best == UINT32_MAX) {
        decide(i);
        continue;
      }
      // The heavier particle survives (the smaller ID on a tie), so histories follow the bulk.
      uint32_t s = i, a = best;
      if (p.mass[a] > p.mass[s] || (p.mass[a] == p.mass[s] && p.id[a] < p.id[s])) std::swap(s, a);
      records.push_back(merge_pair(p, s, a, prm.heat_internal_kinetic, frame, tree.period()));
      if (proposer) proposer->push_back(i);
      used[s] = used[a] = 1;
      drop[a] = 1;
      if (round) {
        updates.back().used = 1;
        updates.push_back({best, 1});
      }
      decide(i);
      decide(best);
    }
    if (!round) break;
    done = !(*round)(updates, own_undecided > 0);
    for (const PairingUpdate& u : updates) {
      used[u.candidate] |= u.used;
      decide(u.candidate);
    }
    updates.clear();
  }
  return records;
}

}  // namespace

std::vector<MergeRecord> merge_gas(ParticleStore& p, const Octree& tree, const MergingParams& prm,
                                   const Frame& frame, double reference_mass,
                                   const std::function<double(double u)>& temperature, std::vector<uint8_t>& drop) {
  std::vector<uint8_t> eligible(p.count(type_gas), 0);
  for (size_t i = 0; i < eligible.size(); ++i) eligible[i] = may_merge(p, i, prm, frame, reference_mass, temperature);
  return pair_greedily(p, tree, eligible, nullptr, prm, frame, reference_mass, nullptr, drop, nullptr);
}

std::vector<MergeRecord> merge_candidates(ParticleStore& p, const Octree& tree, const std::vector<uint8_t>& own,
                                          const MergingParams& prm, const Frame& frame, double reference_mass,
                                          const PairingRound& round, std::vector<uint8_t>& drop,
                                          std::vector<uint32_t>& proposer) {
  const std::vector<uint8_t> eligible(p.count(type_gas), 1);
  return pair_greedily(p, tree, eligible, &own, prm, frame, reference_mass, &round, drop, &proposer);
}

}  // namespace protogal
