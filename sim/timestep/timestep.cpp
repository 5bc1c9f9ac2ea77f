#include "timestep.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "log.hpp"

namespace protogal {

void TimestepParams::declare(Parameters& p) {
  p.declare({.section = "TimeIntegration", .key = "min_step", .type = ParamType::real, .default_value = "0",
             .unit = "internal time",
             .doc = "a particle that wants a shorter step stops the run as a numerical fault, with crash.hdf5 "
                    "(0: no floor; comoving runs: in ln a)",
             .min = 0.0});
  p.declare({.section = "TimeIntegration", .key = "eta", .type = ParamType::real, .default_value = "0.2",
             .doc = "accuracy of the acceleration criterion dt_i = eta sqrt(eps_i / |a_i|), eps the "
                    "Plummer-equivalent softening",
             .min = 1e-6, .max = 10.0});
  p.declare({.section = "TimeIntegration", .key = "max_step", .type = ParamType::real,
             .unit = "internal time",
             .doc = "largest time step, the top of the power-of-two hierarchy (with individual_steps "
                    "false: the one constant step)",
             .min = 1e-300});
  p.declare({.section = "TimeIntegration", .key = "individual_steps", .type = ParamType::boolean,
             .default_value = "true",
             .doc = "individual power-of-two steps; false gives every particle the constant step max_step"});
}

TimestepParams TimestepParams::from(const Parameters& p) {
  TimestepParams t;
  t.eta = p.real("TimeIntegration", "eta");
  t.max_step = p.real("TimeIntegration", "max_step");
  t.individual_steps = p.boolean("TimeIntegration", "individual_steps");
  t.min_step = p.real("TimeIntegration", "min_step");
  return t;
}

int bin_for_step(double dt_wanted, double dt_top) {
  if (!(dt_wanted < dt_top)) return 0;
  if (!(dt_wanted > 0)) return kMaxBin;
  int b = static_cast<int>(std::ceil(std::log2(dt_top / dt_wanted)));
  // Guard against rounding in log2 at exact powers of two.
  while (b > 0 && dt_top / std::ldexp(1.0, b - 1) <= dt_wanted) --b;
  while (b < kMaxBin && dt_top / std::ldexp(1.0, b) > dt_wanted) ++b;
  return b < 0 ? 0 : (b > kMaxBin ? kMaxBin : b);
}

int aligned_bin(int wanted, int64_t tick) {
  int b = wanted;
  while (b < kMaxBin && tick % bin_ticks(b) != 0) ++b;
  return b;
}

int8_t step_span(int64_t begin, int64_t end) {
  int8_t span = -1;
  if (begin >= 0 && end > begin) {  // ticks are never negative; so end - begin cannot overflow
    span = 0;
    while (span < 62 && (int64_t(1) << span) < end - begin) ++span;
  }
  if (end < begin || begin < 0 || step_begin_from(end, span) != begin)
    throw std::logic_error(log::format("step [%lld, %lld) of ticks begins on no multiple of a power of two as long",
                                       static_cast<long long>(begin), static_cast<long long>(end)));
  return span;
}

double acceleration_timestep(double eta, double softening, double acc_norm) {
  if (!(acc_norm > 0)) return std::numeric_limits<double>::infinity();
  return eta * std::sqrt(softening / acc_norm);
}

std::vector<Wakeup> limit_neighbour_steps(std::vector<int8_t>& time_bin, const PairLists& pair_lists,
                                          const std::vector<int64_t>& step_end, int64_t tick,
                                          int max_level_difference, size_t n_gas) {
  const int d = max_level_difference;
  const std::vector<int8_t> wanted(time_bin.begin(), time_bin.begin() + n_gas);
  // One visit per active particle: its bin from its neighbours' wanted bins, then the
  // shortest step it allows its sleeping neighbours. Those sleep, so their bins are not the
  // ones raised here, and the order of the visits cannot matter.
  std::vector<int8_t> required(n_gas, -1);
  PairListVisitor visitor;
  // A group changes nothing when no candidate wants a step more than d levels shorter than
  // any member's, and none asleep has one more than d levels longer than the longest a
  // member can take: most groups, whose lists are then not found.
  visitor.skip_group = [&](std::span<const uint32_t> members, const std::vector<uint32_t>& candidates) {
    int longest_member = kMaxBin, shortest_member = 0, shortest = 0, longest_asleep = kMaxBin;
    for (uint32_t i : members) {
      longest_member = std::min(longest_member, int(wanted[i]));
      shortest_member = std::max(shortest_member, int(wanted[i]));
    }
    for (uint32_t j : candidates) {
      shortest = std::max(shortest, int(wanted[j]));
      if (step_end[j] != tick) longest_asleep = std::min(longest_asleep, int(wanted[j]));
    }
    return shortest - d <= longest_member && longest_asleep >= std::max(shortest_member, shortest - d) - d;
  };
  visitor.visit = [&](uint32_t i, const uint32_t* list, size_t n) {
    int bin = wanted[i];
    for (size_t q = 0; q < n; ++q) bin = std::max(bin, int(wanted[list[q]]) - d);
    bin = std::min(bin, kMaxBin);
    time_bin[i] = static_cast<int8_t>(bin);
    const int allowed = std::max(0, bin - d);
    for (size_t q = 0; q < n; ++q) {
      const uint32_t j = list[q];
      if (step_end[j] == tick || wanted[j] >= allowed) continue;  // active, or short enough
      std::atomic_ref<int8_t> r(required[j]);
      int8_t seen = r.load(std::memory_order_relaxed);
      while (seen < allowed && !r.compare_exchange_weak(seen, int8_t(allowed), std::memory_order_relaxed)) {}
    }
  };
  pair_lists(visitor);
  std::vector<Wakeup> wake;
  for (size_t j = 0; j < required.size(); ++j) {
    if (required[j] < 0) continue;
    const int64_t new_end = next_boundary(required[j], tick);
    if (new_end < step_end[j]) wake.push_back({uint32_t(j), required[j], new_end});
  }
  return wake;
}

}  // namespace protogal
