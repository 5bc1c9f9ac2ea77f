// The integrator: kick-drift-kick leapfrog on the block-step hierarchy, with outputs,
// statistics and checkpoints at exact synchronisation points.
//
// The time line (static or comoving: timeline.hpp) says where the run is and gives the
// drift and kick factors and the frame every module computes in; the run's tables and
// progress lines are run_output.hpp; checkpoints are checkpoint.cpp. A step: drift all,
// find the active particles, build the tree, predict the gas state, SPH density, gravity,
// SPH forces, closing half-kicks, statistics and outputs at synchronisation points
// (merging there), new steps and their opening half-kicks. Comoving runs put the isolated
// region in vacuum: its comoving force is the particles' plus (Omega0 H0^2 / 2)(x - x_cm),
// which removes the uniform background (docs/physics.md#comoving-runs).
#pragma once
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "cooling/cooling.hpp"
#include "domain.hpp"
#include "frame.hpp"
#include "gas_halo.hpp"
#include "gravity.hpp"
#include "hydro/sph.hpp"
#include "merging/merging.hpp"
#include "octree.hpp"
#include "params.hpp"
#include "processes.hpp"
#include "run_output.hpp"
#include "snapshot.hpp"
#include "statistics.hpp"
#include "timeline.hpp"
#include "timestep/timestep.hpp"

namespace protogal::h5 {
class Handle;
}

namespace protogal {

/// Set by the SIGINT/SIGTERM handler; the run checkpoints and stops after the current step.
extern std::atomic<int> g_stop_signal;
/// Set by the SIGUSR1 handler; the run checkpoints after the current step and goes on.
extern std::atomic<int> g_checkpoint_signal;

/// The run's counters and sums beyond the time line's position (checkpointed).
struct RunState {
  uint64_t step = 0;        ///< steps taken since the start of the run
  int next_snapshot = 0;    ///< number of the next snapshot file
  double next_stat_time = 0;
  double wall_before = 0;   ///< wall seconds spent before the last restart
  double cpu_before = 0;    ///< CPU seconds spent before the last restart
  double radiated = 0;      ///< energy radiated away by cooling since the start (internal units)
  double gas_reference_mass = 0;  ///< mean initial gas particle mass (merging's mass ceiling)
  uint64_t merges = 0;
  LayzerIrvine layzer_irvine;     ///< comoving runs
  ConservationGuard guard;
};

class Simulation {
 public:
  /// Declares every parameter protogal-sim reads.
  static void declare(Parameters& p);

  explicit Simulation(const Parameters& params);
  /// On the processes of `processes` (issue 15: collisionless isolated runs; each process
  /// evolves the particles of its domain, rank 0 writes the files).
  Simulation(const Parameters& params, const ProcessGroup& processes);

  /// Reads the initial conditions, computes the first forces, writes snapshot 0.
  void start();
  /// Loads the latest checkpoint instead of the initial conditions.
  void resume();
  /// Runs to the end. Returns 0 when finished, 3 when stopped early with a checkpoint (a
  /// signal, a STOP file, Restart:stop_after_steps), 4 when the conservation guard stopped
  /// it, 5 on a numerical fault (with crash.hdf5 in the output folder).
  int run();
  /// Progress lines on stderr even under -q (protogal-sim --progress), labelled `name`.
  void show_progress(const std::string& name) { outputs_.progress().configure(name, true); }

  const ParticleStore& particles() const { return snap_.particles; }
  /// Integration time: internal time, or ln a in comoving runs.
  double time() const { return line_.time(); }
  /// a in comoving runs, 1 otherwise.
  double scale_factor() const { return line_.scale_factor(); }

 private:
  /// Reads the initial conditions and adopts their units and cosmology; returns t_begin.
  double read_initial_conditions();
  /// Runs in the unit system `u` (from the initial conditions or a checkpoint), on a
  /// comoving time line when `cosmology` is given, a static one otherwise.
  void adopt_units(const UnitSystem& u, const Cosmology* cosmology);
  /// The unit system the cooling module sees: physical cgs, the h factors taken out.
  UnitSystem cooling_units(const Cosmology* cosmology) const;
  void setup_hydro();
  void predict_gas();
  /// Comoving runs: a step's kick factors to the present tick, gravity and hydro from its
  /// middle and hydro from its beginning, which predict_gas applies.
  struct StepFactors {
    int64_t begin, end;
    std::array<double, 3> kicks;
    static bool before(const StepFactors& s, std::pair<int64_t, int64_t> step) {
      return std::pair{s.begin, s.end} < step;
    }
  };
  /// The factors of every step among the first n particles', sorted by step.
  std::vector<StepFactors> step_factors(size_t n);
  static const std::array<double, 3>& factors_of(const std::vector<StepFactors>& steps, int64_t begin, int64_t end);
  int wanted_bin(uint32_t i) const;
  /// The next bins of the listed particles (their criteria, then the limiter).
  void choose_bins(const std::vector<uint32_t>& which);
  /// Their next steps from the chosen bins, aligned to their boundaries, and the opening half-kicks.
  void open_steps(const std::vector<uint32_t>& which);
  /// The time-step limiter over this step's active gas particles (after the force loop).
  void limit_timesteps();
  /// Kicks u of gas particle i over a hydrodynamic factor dt (cooling included); returns the
  /// energy radiated.
  double kick_internal_energy(uint32_t i, double dt);
  /// Kicks particle i (velocity, and u for gas); returns the energy radiated.
  double apply_kick(uint32_t i, const KickFactors& f);
  /// Kicks every listed particle i over ticks `ticks(i)` = [tick0, tick1], in parallel.
  template <class Ticks>
  void kick_all(const std::vector<uint32_t>& which, Ticks&& ticks);
  /// Adds energy radiated by this process's gas to the run's sum (with several processes at
  /// the next sum_radiated, which every process calls at once).
  void note_radiated(double e);
  void sum_radiated();
  /// Kicks particle i (velocity, and u for gas) over ticks [tick0, tick1] of the segment.
  void kick(uint32_t i, double tick0, double tick1);
  /// Merges gas at a synchronisation point; returns true (and refreshes `active`) if any merged.
  bool merge_step(std::vector<uint32_t>& active);
  /// Gravity and SPH forces on the particles `which` (store indices, ascending).
  void compute_forces(const std::vector<uint32_t>& which, bool use_old_acc);
  bool do_step();  ///< false when the run has reached its end
  /// TreePM: the kick that makes the held long-range force act as GADGET's split would.
  void correct_long_range_kicks(int64_t sync_tick);
  void write_statistics(bool force);
  /// Writes the state as a snapshot at `path` in the files' conventions (time or a,
  /// GADGET's velocity variable); `set`: this process's piece of a multi-file snapshot,
  /// otherwise on several processes one file that rank 0 writes (every process calls).
  void write_state(const std::string& path, const SnapshotSet* set = nullptr);
  void write_output();
  void write_checkpoint();
  /// Several processes: the rows each holds (all of them, gas first) and of them the gas.
  struct CheckpointLayout {
    std::vector<uint64_t> rows, gas_rows;
  };
  CheckpointLayout checkpoint_layout() const;  ///< every process takes part; empty on one
  /// Rank 0: the state, and the particles' datasets, or with `pieces` the name of the
  /// directory beside it whose files hold them (every process calls write_checkpoint_rows).
  void write_checkpoint_file(const std::string& path, const std::string& pieces, const CheckpointLayout& layout);
  /// The particle datasets of this process's rows into `group`: with `writers` the run's
  /// processes, one file that rank 0 writes (`group` only there, null elsewhere; every
  /// process takes part);
  /// with one process, this process's own file.
  void write_checkpoint_rows(const h5::Handle* group, const ProcessGroup& writers);
  /// Several processes: each process's rows and the domain cut, as attributes of `group`.
  void write_checkpoint_layout(const h5::Handle& group, const CheckpointLayout& layout) const;
  /// Each process its own file of the checkpoint's rows; then rank 0 the state naming them.
  void write_checkpoint_pieces(const std::string& path, const CheckpointLayout& layout);
  std::string checkpoint_path() const;
  void resume_whole();  ///< the latest good checkpoint (its previous one if damaged), each process its rows
  RunOutputs::Lengths resume_from(const std::string& checkpoint);  ///< the tables' lengths then
  void read_checkpoint_particles(const h5::Handle& group, const std::string& path);
  double wall_seconds() const;
  double cpu_seconds() const;
  void progress_line();
  RunCounts counts() const;
  // Several processes (domains.cpp). Each process holds the particles of its domain, in the
  // order of the whole store (origin_: their indices there).
  /// After reading a share of the initial conditions or of a checkpoint on each process
  /// (origin_ set), each keeps its domain's particles; a checkpoint's own rows stay.
  void keep_own_domain();
  /// At the start of a run, once each process holds its domain: each process's store in the
  /// order of the domains' curve (by type, gas first), and on several processes the
  /// particles' places in the whole store (origin_) that order's, the same for any number
  /// of processes. The tree reads positions and masses from the store, so its walks then
  /// read nearby memory for nearby particles.
  void order_store_along_curve();
  /// Cuts the domains afresh, in the cube of every particle now doubled about its centre,
  /// by each particle's work since the last cut (+1, so that none weighs nothing), and moves
  /// the particles to their owners. At a synchronisation point out of balance, or at any step
  /// when a particle has left the cube.
  void redistribute();
  /// Sends the particles that the drift took out of their process's domain to the domain's
  /// owner, the cut kept: a crosser left where it was stretches its process's cells across
  /// the boundary and costs every walk there (docs/scaling.md).
  void send_crossers_to_owners();
  /// Every particle to process dest[i] with all its state; each process's store then in the
  /// order of the whole store.
  void send_particles(std::vector<int> dest);
  /// One round of it: the first `batch` particles of this process with dest[i] != rank,
  /// and `dest` updated to the new store.
  void send_particles_round(std::vector<int>& dest, size_t batch);
  /// Frees what the last force computation built over the store (the tree, the ghosts, the
  /// predicted gas state), which the next one makes afresh: before a send of more than a
  /// step's crossers, or one in which the store outgrows its room.
  void free_force_structures();
  /// At a synchronisation point: redistributes when the work of the last top step was out
  /// of balance by more than Processes:imbalance (the particles' next bins chosen).
  void rebalance_if_needed();
  /// SPH density and h of the listed gas with the halo of the other processes' gas, which
  /// grows until it holds every target's kernel.
  HydroStats density_on_processes(const std::vector<uint32_t>& gas);
  /// SPH forces of the listed gas with the halo of every gas particle in a pair with one.
  void forces_on_processes(const std::vector<uint32_t>& gas);
  /// Merging on several processes: each process pairs its gas that may merge, with copies of
  /// the others' near it, in rounds that give the pairs of one process (merge_candidates),
  /// and each owner takes the merged state or drops the particle (marked in `drop`); the
  /// records of all merges on rank 0, in one process's order.
  std::vector<MergeRecord> merge_on_processes(std::vector<uint8_t>& drop);
  /// The limiter with the neighbours' bins from their processes; the sleeping particles of
  /// this process that any process's limiter wakes.
  std::vector<Wakeup> limit_timesteps_on_processes();
  /// The centre of mass of all processes' particles.
  Vec3 centre_of_mass() const;
  size_t total_particles() const;

  /// Checks the particles just given forces for NaN or infinite values, negative u or
  /// density and steps below TimeIntegration:min_step; sets fault_ naming the first.
  void check_numerics(const std::vector<uint32_t>& which);
  /// Writes crash.hdf5 (the state at the fault, for our tools and yt) and says why.
  int stop_on_fault();

  const Parameters& params_;
  const ProcessGroup& processes_;
  std::vector<uint64_t> origin_;  ///< several processes: each particle's index in the whole store
  std::vector<uint64_t> work_;    ///< ... each particle's gravity interactions since the last cut
  double imbalance_limit_ = 0.1;
  size_t records_per_round_ = 0;   ///< Processes:records_per_round (0: automatic)
  bool file_per_process_ = false;  ///< Output:file_per_process
  bool checkpoint_per_process_ = false;  ///< Restart:file_per_process
  uint64_t rebalances_ = 0;
  uint64_t crossers_sent_ = 0;  ///< particles sent to the owner of the domain they drifted into
  uint64_t merge_rounds_ = 0;   ///< rounds of merging's pairing between the processes
  Domain domain_;               ///< the last cut (its cube and keys)
  bool resumed_ = false;           ///< the state comes from a checkpoint (steps chosen)
  bool resumed_own_rows_ = false;  ///< ... and each process read the rows it wrote
  UnitSystem units_;
  Gravity gravity_;
  TimestepParams ts_;
  HydroParams hydro_;
  Cooling cooling_;
  MergingParams merging_;
  TimeLine line_;
  Frame frame_;  ///< the frame of the last force computation (the kicks and steps use it too)
  Octree tree_;
  RunOutputs outputs_;
  bool has_gas_ = false;
  SphState now_;  ///< gas state at the current tick (predicted between kicks); on several processes the halo's ghosts follow the own gas
  Snapshot snap_;
  RunState st_;
  /// Each particle's current step in ticks of the segment: its end, and its span, from
  /// which step_begin() gives its beginning (timestep/step_span).
  std::vector<int64_t> step_end_;
  std::vector<int8_t> step_span_;
  int64_t step_begin(size_t i) const { return step_begin_from(step_end_[i], step_span_[i]); }
  void set_step(size_t i, int64_t begin, int64_t end) {
    step_end_[i] = end;
    step_span_[i] = step_span(begin, end);
  }
  /// Every particle's step empty, at `tick`.
  void empty_steps(size_t n, int64_t tick) {
    step_end_.assign(n, tick);
    step_span_.assign(n, -1);
  }
  std::string out_dir_, basename_;
  double stat_interval_ = 0;
  double checkpoint_interval_ = 0;
  int64_t stop_after_steps_ = 0;
  double wall_limit_ = 0;     ///< Restart:wall_limit_s, from this process's start
  double longest_write_ = 0;  ///< of a snapshot or checkpoint in this process's run, s
  double wall_start_ = 0, cpu_start_ = 0, last_checkpoint_wall_ = 0;
  uint64_t interactions_ = 0;
  uint64_t bytes_sent_ = 0;  ///< what this process's gravity exchange sent so far (this run, not checkpointed); the halo counts its own
  uint64_t imported_particles_ = 0;  ///< ... the other processes' particles its gravity walks imported
  double exchange_cpu_seconds_ = 0;  ///< ... and the CPU seconds of gravity's exchange work
  size_t last_active_ = 0;
  uint64_t woken_ = 0;  ///< particles whose step the limiter shortened
  double radiated_here_ = 0;  ///< several processes: radiated here since the last sum_radiated
  std::string guard_stop_;  ///< why the conservation guard stops the run ("" while it goes on)
  std::string fault_;       ///< a numerical fault of the last force computation ("" if none)
  std::vector<uint32_t> active_gas_;                  ///< this step's active gas particles
  std::vector<Vec3> hydro_acc_;  ///< comoving runs: the hydrodynamic part of each gas particle's acc
  GasHalo halo_;  ///< several processes: the gas of the last SPH pass, own and the others' near it
  Timers timers_;
};

}  // namespace protogal
