// The integrator: kick-drift-kick leapfrog on the block-step hierarchy, with outputs,
// statistics and checkpoints at exact synchronisation points.
//
// The run is cut into segments between consecutive "sync targets" (start, every output
// time, end); each segment is an integer number of top steps, so every output time is
// reached exactly with all particles synchronised.
//
// Comoving runs (cosmological initial conditions) integrate in ln a on the same ticks, with
// positions comoving, velocities w = a^2 dx/dt and GADGET-2's factors: drift int dt/a^2,
// gravity kick int dt/a, hydrodynamic kick and cooling int dt. The isolated region sits in
// vacuum: its comoving force is the particles' plus (Omega0 H0^2 / 2) (x - x_cm), which removes the
// uniform background (docs/physics.md#comoving-runs).
#pragma once
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "cooling/cooling.hpp"
#include "cosmology.hpp"
#include "gravity/gravity.hpp"
#include "hydro/sph.hpp"
#include "merging/merging.hpp"
#include "params.hpp"
#include "progress.hpp"
#include "snapshot.hpp"
#include "statistics.hpp"
#include "timestep/timestep.hpp"

namespace protogal {

/// Set by the SIGINT/SIGTERM handler; the run checkpoints and stops after the current step.
extern std::atomic<int> g_stop_signal;

struct RunState {
  int segment = 0;          ///< current segment: sync_times[segment] .. sync_times[segment + 1]
  int64_t tick = 0;         ///< ticks since the segment began
  int64_t top_steps = 0;    ///< top steps in this segment
  double dt_top = 0;        ///< length of one top step
  uint64_t step = 0;        ///< steps taken since the start of the run
  int next_snapshot = 0;    ///< number of the next snapshot file
  double next_stat_time = 0;
  uint64_t energy_bytes = 0, timesteps_bytes = 0;
  double wall_before = 0;   ///< wall seconds spent before the last restart
  double cpu_before = 0;    ///< CPU seconds spent before the last restart
  double radiated = 0;      ///< energy radiated away by cooling since the start (internal units)
  double gas_reference_mass = 0;  ///< mean initial gas particle mass (merging's mass ceiling)
  uint64_t merges_bytes = 0;      ///< length of merges.csv at the last checkpoint
  uint64_t merges = 0;
  // Comoving runs: the Layzer-Irvine integral int (2K + W + 3(gamma-1) U) dln a (trapezoid
  // over full synchronisation points) and its last integrand.
  double li_integral = 0, li_last_integrand = 0, li_last_time = 0;
  bool li_started = false;
};

struct Timers {
  double tree = 0, walk = 0, density = 0, hydro = 0, integrate = 0, stats = 0, io = 0, merging = 0;
  double kicks = 0;  ///< part of `integrate`: the kicks of velocities and internal energies, cooling included
};

class Simulation {
 public:
  /// Declares every parameter protogal-sim reads.
  static void declare(Parameters& p);

  explicit Simulation(const Parameters& params);

  /// Reads the initial conditions, computes the first forces, writes snapshot 0.
  void start();
  /// Loads the latest checkpoint instead of the initial conditions.
  void resume();
  /// Runs to the end. Returns 0 when finished, 3 when stopped early with a checkpoint.
  int run();
  /// Progress lines on stderr even under -q (protogal-sim --progress), labelled `name`.
  void show_progress(const std::string& name) { progress_.configure(name, true); }

  const ParticleStore& particles() const { return snap_.particles; }
  /// Integration time: internal time, or ln a in comoving runs.
  double time() const;
  /// a in comoving runs, 1 otherwise.
  double scale_factor() const { return comoving_ ? std::exp(time()) : 1.0; }

 private:
  void setup_sync_times(double t_begin);
  void begin_segment();
  void setup_hydro();
  /// Runs in the unit system `u` (from the initial conditions or a checkpoint).
  void adopt_units(const UnitSystem& u);
  void predict_gas();
  int wanted_bin(uint32_t i) const;
  void assign_bins_and_open(const std::vector<uint32_t>& which);
  /// The time-step limiter over this step's active gas particles (after the force loop).
  void limit_timesteps();
  /// Kicks u of gas particle i over a hydrodynamic factor dt (cooling included); returns the
  /// energy radiated.
  double kick_internal_energy(uint32_t i, double dt);
  struct KickFactors {
    double gravity = 0, hydro = 0;  ///< static runs: both dt; comoving: int dt/a and int dt
  };
  KickFactors kick_factors(double tick0, double tick1);
  /// Kicks particle i (velocity, and u for gas); returns the energy radiated.
  double apply_kick(uint32_t i, const KickFactors& f);
  /// Kicks every listed particle i over ticks `ticks(i)` = [tick0, tick1], in parallel.
  template <class Ticks>
  void kick_all(const std::vector<uint32_t>& which, Ticks&& ticks);
  /// Kicks particle i (velocity, and u for gas) over ticks [tick0, tick1] of the segment.
  void kick(uint32_t i, double tick0, double tick1);
  /// Drift factor from tick t0 to t1: their time difference, or int dt/a^2 when comoving.
  double drift_factor(int64_t t0, int64_t t1);
  struct Integrals {
    double drift = 0, gravity = 0, hydro = 0;
  };
  /// Comoving runs: the three factors from the start of the segment to `tick` (cached).
  const Integrals& integrals_to(double tick);
  /// Comoving runs: a-dependent settings before a force computation (softening, SPH frame).
  void set_frame();
  /// The unit system the cooling module sees: physical cgs, the h factors taken out.
  UnitSystem cooling_units() const;
  /// Reads the ICs' cosmology and turns comoving integration on.
  void setup_comoving(const std::string& ic);
  /// Merges gas at a synchronisation point; returns true (and refreshes `active`) if any merged.
  bool merge_step(std::vector<uint32_t>& active);
  void compute_forces(const std::vector<uint32_t>& which, bool use_old_acc);
  bool do_step();  ///< false when the run has reached its end
  void write_statistics(bool force);
  void write_output();
  void write_checkpoint();
  std::string checkpoint_path() const;
  double wall_seconds() const;
  double cpu_seconds() const;
  void progress_line(bool force);
  /// "z = 3.2" or "t = 0.4": the integration time `t` as a person reads it.
  std::string when(double t) const;
  /// "z = 3.2 -> 0" or "t = 0.4 -> 3": where the run is at time `t` and where it ends.
  std::string time_line(double t) const;
  void write_timing() const;

  const Parameters& params_;
  UnitSystem units_;
  Gravity gravity_;
  TimestepParams ts_;
  HydroParams hydro_;
  Cooling cooling_;
  MergingParams merging_;
  std::ofstream merges_;
  bool has_gas_ = false;
  SphState now_;  ///< gas state at the current tick (predicted between kicks)
  Snapshot snap_;
  RunState st_;
  std::vector<int64_t> step_begin_, step_end_;  ///< each particle's current step, in ticks of the segment
  std::vector<double> sync_times_;
  std::string out_dir_, basename_;
  double stat_interval_ = 0;
  double checkpoint_interval_ = 0;
  int64_t stop_after_steps_ = 0;
  StatisticsFile energy_;
  std::ofstream timesteps_;
  double wall_start_ = 0, cpu_start_ = 0, last_checkpoint_wall_ = 0;
  uint64_t interactions_ = 0;
  size_t last_active_ = 0;
  uint64_t woken_ = 0;  ///< particles whose step the limiter shortened
  std::vector<uint32_t> active_gas_;                  ///< this step's active gas particles
  std::vector<std::vector<uint32_t>> neighbours_;     ///< their SPH neighbours (from the force loop)
  bool comoving_ = false;
  std::optional<Background> background_;
  std::array<double, num_types> softening_comoving_{};  ///< Gravity:softening_typeN before the physical cap
  std::vector<Vec3> hydro_acc_;  ///< comoving runs: the hydrodynamic part of each gas particle's acc
  std::unordered_map<int64_t, Integrals> integrals_;  ///< keyed by 2 x tick, for this segment
  std::array<std::pair<int64_t, const Integrals*>, 64> recent_integrals_{};  ///< memo of integrals_ look-ups
  Timers timers_;
  ProgressReporter progress_;
};

}  // namespace protogal
