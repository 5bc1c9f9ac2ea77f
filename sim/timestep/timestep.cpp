#include "timestep.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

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

double acceleration_timestep(double eta, double softening, double acc_norm) {
  if (!(acc_norm > 0)) return std::numeric_limits<double>::infinity();
  return eta * std::sqrt(softening / acc_norm);
}

std::vector<Wakeup> limit_neighbour_steps(std::vector<int8_t>& time_bin, const std::vector<uint32_t>& active_gas,
                                          const std::vector<std::vector<uint32_t>>& neighbours,
                                          const std::vector<int64_t>& step_end, int64_t tick,
                                          int max_level_difference, size_t n_gas) {
  const int d = max_level_difference;
  const std::vector<int8_t> wanted(time_bin.begin(), time_bin.begin() + n_gas);
  const auto n_active = static_cast<int64_t>(active_gas.size());
#pragma omp parallel for schedule(dynamic, 64)
  for (int64_t a = 0; a < n_active; ++a) {
    const uint32_t i = active_gas[a];
    int bin = wanted[i];
    for (uint32_t j : neighbours[a]) bin = std::max(bin, int(wanted[j]) - d);
    time_bin[i] = static_cast<int8_t>(std::min(bin, kMaxBin));
  }
  std::vector<int8_t> required(n_gas, -1);
#pragma omp parallel for schedule(dynamic, 64)
  for (int64_t a = 0; a < n_active; ++a) {
    const int allowed = std::max(0, int(time_bin[active_gas[a]]) - d);
    for (uint32_t j : neighbours[a]) {
      if (step_end[j] == tick || time_bin[j] >= allowed) continue;  // active, or short enough
      std::atomic_ref<int8_t> r(required[j]);
      int8_t seen = r.load(std::memory_order_relaxed);
      while (seen < allowed && !r.compare_exchange_weak(seen, int8_t(allowed), std::memory_order_relaxed)) {}
    }
  }
  std::vector<Wakeup> wake;
  for (size_t j = 0; j < required.size(); ++j) {
    if (required[j] < 0) continue;
    const int64_t new_end = next_boundary(required[j], tick);
    if (new_end < step_end[j]) wake.push_back({uint32_t(j), required[j], new_end});
  }
  return wake;
}

}  // namespace protogal
