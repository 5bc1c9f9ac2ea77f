// Individual time steps on a power-of-two hierarchy (block steps).
//
// Time inside one "top step" of length dt_top is counted in integer ticks,
// 2^kMaxBin of them, so that synchronisation is exact and a restart reproduces the
// same sequence of steps bit for bit. A particle in bin b takes steps of
// 2^(kMaxBin - b) ticks, i.e. dt_top / 2^b; a step may only start at a multiple of
// its own length.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "params.hpp"
#include "particles.hpp"
#include "sph_density.hpp"

namespace protogal {

inline constexpr int kMaxBin = 40;

inline int64_t bin_ticks(int bin) { return int64_t(1) << (kMaxBin - bin); }

struct TimestepParams {
  double eta = 0.2;             ///< dt_i = eta * sqrt(eps_i / |a_i|)
  double max_step = 0.01;       ///< largest step (internal time); the top of the hierarchy
  bool individual_steps = true; ///< false: every particle takes the top step (constant step)
  double min_step = 0;          ///< a step below this is a numerical fault (0: no floor)

  static void declare(Parameters& p);
  static TimestepParams from(const Parameters& p);
};

/// Bin wanted by the acceleration criterion for a step of at most `dt_wanted`, given the
/// top step `dt_top`: the smallest b with dt_top / 2^b <= dt_wanted (clamped to [0, kMaxBin]).
int bin_for_step(double dt_wanted, double dt_top);

/// Bin to take at tick `tick` when the criterion asks for `wanted`: a step may only start
/// at a multiple of its length, so longer steps wait for their boundary.
int aligned_bin(int wanted, int64_t tick);

/// The acceleration criterion dt = eta * sqrt(eps / |a|) (infinite for a = 0).
double acceleration_timestep(double eta, double softening, double acc_norm);

/// The end of the step of `bin` a woken particle takes at `tick`: the next boundary of that length.
inline int64_t next_boundary(int bin, int64_t tick) { return (tick / bin_ticks(bin) + 1) * bin_ticks(bin); }

/// A step [begin, end) of ticks is kept as its end and one byte, 9 bytes where two ticks
/// took 16: every step begins at a multiple of a power of two of ticks at least as long as
/// itself (its bin's length, or after the limiter shortened it its old bin's), so the
/// smallest such power 2^span gives the beginning back, begin = floor((end - 1) / 2^span)
/// 2^span; span = -1 for an empty step (begin = end, at a synchronisation point). Throws
/// std::logic_error for a step that begins on no such power.
int8_t step_span(int64_t begin, int64_t end);
inline int64_t step_begin_from(int64_t end, int8_t span) { return span < 0 ? end : ((end - 1) >> span) << span; }

/// A sleeping particle whose step the limiter cuts: to end at `step_end`, in `bin`.
struct Wakeup {
  uint32_t particle = 0;
  int8_t bin = 0;
  int64_t step_end = 0;
};

/// The time-step limiter of Saitoh & Makino (2009, ApJ 697, L99): a gas particle's
/// neighbours may take steps at most 2^max_level_difference longer. Active particles (their
/// wanted bins in `time_bin`) adopt that limit from their neighbours' wanted bins; sleeping
/// neighbours with longer steps are returned, in index order, with their step cut to end at
/// the next boundary of the allowed length. `pair_lists` visits the pair neighbours of every
/// active gas particle; every bin is read before any is raised and the rest are maxima, so
/// the result does not depend on the order or the number of threads.
std::vector<Wakeup> limit_neighbour_steps(std::vector<int8_t>& time_bin, const PairLists& pair_lists,
                                          const std::vector<int64_t>& step_end, int64_t tick,
                                          int max_level_difference, size_t n_gas);

}  // namespace protogal
