#include "timestep.hpp"

#include <cmath>
#include <limits>

namespace protogal {

void TimestepParams::declare(Parameters& p) {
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

}  // namespace protogal
