// The run's time line, static or comoving, in one object: where the run is, the
// synchronisation targets (start, outputs, end), the drift and kick factors between ticks,
// the frame of the moment (a, H, the softening under its physical cap) and the velocity
// convention of the files.
//
// The run is cut into segments between consecutive sync targets; each segment is an
// integer number of top steps, and inside a top step time is counted in 2^kMaxBin ticks,
// so every output time is reached exactly with all particles synchronised. Static runs
// count internal time and their factors are dt. Comoving runs count ln a, with velocities
// w = a^2 dx/dt and GADGET-2's factors: drift int dt/a^2, gravity kick int dt/a, hydrodynamic
// kick and cooling int dt (docs/physics.md#comoving-runs).
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "cosmology.hpp"
#include "frame.hpp"
#include "params.hpp"

namespace protogal {

struct KickFactors {
  double gravity = 0, hydro = 0;  ///< static runs: both dt; comoving: int dt/a and int dt
};

class TimeLine {
 public:
  /// Where the run is: checkpointed as it is.
  struct Position {
    int segment = 0;        ///< current segment: sync_times[segment] .. sync_times[segment + 1]
    int64_t tick = 0;       ///< ticks since the segment began
    int64_t top_steps = 0;  ///< top steps in this segment
    double dt_top = 0;      ///< length of one top step
  };

  /// TimeIntegration:time_begin and time_end, Output:delta_time and output_list.
  static void declare(Parameters& p);

  TimeLine() = default;
  /// Static runs (no background) or comoving ones; `softening` are the Gravity:softening_typeN
  /// and `cap` their physical caps (0: none).
  TimeLine(std::optional<Background> background, const std::array<double, num_types>& softening,
           const std::array<double, num_types>& cap);

  /// The sync targets from t_begin (ln a when comoving), TimeIntegration:time_end and the
  /// Output section; an output listed at the end is the end, silently.
  void plan(const Parameters& params, double t_begin);
  /// Resumes at `sync_times`, `position` (a checkpoint).
  void restore(std::vector<double> sync_times, const Position& position);
  /// Starts segment `pos.segment` with top steps of at most `max_step`.
  void begin_segment(double max_step);

  bool comoving() const { return background_.has_value(); }
  const Background& background() const { return *background_; }
  const std::vector<double>& sync_times() const { return sync_times_; }
  const Position& position() const { return pos_; }
  int64_t tick() const { return pos_.tick; }
  double tick_length() const;
  /// Moves to tick `t` of this segment.
  void advance_to(int64_t t) { pos_.tick = t; }
  /// True at the end of the segment; then next_segment() moves on (false past the last).
  bool segment_done() const;
  bool next_segment(double max_step);

  /// Integration time: internal time, or ln a.
  double time() const;
  double scale_factor() const;
  /// The frame at the current tick.
  Frame frame() const;
  /// Drift factor from tick t0 to t1: their time difference, or int dt/a^2 when comoving.
  double drift_factor(int64_t t0, int64_t t1);
  KickFactors kick_factors(double tick0, double tick1);
  struct Integrals {
    double drift = 0, gravity = 0, hydro = 0;
  };
  /// Comoving runs: the three factors from the start of the segment to `tick` (cached).
  const Integrals& integrals_to(double tick);

  /// "z = 3.2" or "t = 0.4": integration time `t` as a person reads it.
  std::string when(double t) const;
  /// "z = 3.2 -> 0" or "t = 0.4 -> 3".
  std::string span(double t) const;
  /// Fraction of the run done at time t: in a for comoving runs (the better clock for the
  /// time left, as the work per unit ln a grows with structure), in t otherwise.
  double fraction_done(double t) const;

  /// Files hold the run's velocity variable divided by this: GADGET's v_pec / sqrt(a) =
  /// w / a^1.5 in comoving runs, 1 in static ones.
  double file_velocity_divisor() const;

 private:
  std::optional<Background> background_;
  std::array<double, num_types> softening_{}, cap_{};
  std::vector<double> sync_times_;
  Position pos_;
  std::unordered_map<int64_t, Integrals> integrals_;  ///< keyed by 2 x tick, for this segment
  std::array<std::pair<int64_t, const Integrals*>, 64> recent_integrals_{};  ///< memo of integrals_ look-ups
};

}  // namespace protogal
