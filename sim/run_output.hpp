// What a run writes besides its snapshots: energy.csv (one row per synchronisation point),
// timesteps.csv (one row per step), merges.csv (one row per merge), timing.csv (where the
// time went) and the progress lines. The tables are append-only; a checkpoint records
// their lengths and a resumed run cuts them back to those, so a restart ends bit-identical.
#pragma once
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "merging/merging.hpp"
#include "progress.hpp"
#include "statistics.hpp"
#include "units.hpp"

namespace protogal {

/// Wall seconds per part of the run.
struct Timers {
  double tree = 0, walk = 0, density = 0, hydro = 0, integrate = 0, stats = 0, io = 0, merging = 0;
  double kicks = 0;  ///< part of `integrate`: the kicks of velocities and internal energies, cooling included
  double domains = 0;  ///< several processes: cutting the domains and sending particles to their owners
};

/// Counts for timing.csv.
struct RunCounts {
  uint64_t steps = 0, woken = 0, merges = 0;
  uint64_t interactions = 0;  ///< gravity's, all processes
  int processes = 1;
  uint64_t bytes_sent = 0;  ///< several processes: what gravity and SPH sent between them, all processes
  uint64_t rebalances = 0;  ///< ... how often the domains were cut afresh
  double communication = 0; ///< ... the mean over processes of the seconds spent in their calls to each other
  uint64_t imported_particles = 0;  ///< ... the particles of other processes' trees that gravity walked, all processes
  double exchange_cpu = 0;  ///< ... and the mean over processes of gravity's exchange_cpu_seconds
  uint64_t crossers_sent = 0;  ///< ... particles sent to the owner of the domain they drifted into
  uint64_t merge_rounds = 0;   ///< ... the rounds of exchanges in which merging paired the gas
  uint64_t sph_bytes_sent = 0;   ///< ... of bytes_sent, what the SPH halo sent (GasHalo::Counts)
  uint64_t ghosts_received = 0;  ///< ... the other processes' gas copied into the halos, all processes and exchanges
  double sph_exchange_cpu = 0;   ///< ... the mean over processes of the halo exchange's CPU seconds
};

class RunOutputs {
 public:
  /// Lengths of the tables (what a checkpoint records).
  struct Lengths {
    uint64_t energy = 0, timesteps = 0, merges = 0;
  };

  explicit RunOutputs(std::string directory) : dir_(std::move(directory)) { progress_.configure(dir_, false); }
  /// New tables (merges.csv only with merging); `cooling` goes into energy.csv's header.
  void open(const UnitSystem& units, const std::string& cooling, bool merging);
  /// The tables of a resumed run, cut back to their lengths at the checkpoint.
  void resume(const UnitSystem& units, bool merging, const Lengths& at_checkpoint);
  Lengths lengths() const;

  void statistics(double time, const GlobalStats& s, double wall) {
    if (active_) energy_.write(time, s, wall);
  }
  void step(uint64_t step, double time, double dt, size_t active, uint64_t interactions, double wall);
  void merges(double time, const std::vector<MergeRecord>& records);
  /// timing.csv and its summary line.
  void timing(const Timers& t, double wall, double cpu, const RunCounts& counts) const;

  ProgressReporter& progress() { return progress_; }
  /// Several processes: the tables are rank 0's; on the others every write is skipped.
  void mute() { active_ = false; }

 private:
  bool active_ = true;
  std::string dir_;
  StatisticsFile energy_;
  std::ofstream timesteps_, merges_;
  uint64_t timesteps_bytes_ = 0, merges_bytes_ = 0;
  ProgressReporter progress_;
};

}  // namespace protogal
