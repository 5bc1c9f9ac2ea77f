// Setting up a run: the parameters protogal-sim reads, the initial conditions with their
// units and cosmology, the time line, and the first forces, statistics and snapshot.
#include <cmath>
#include <filesystem>

#include "atomic_file.hpp"
#include "clock.hpp"
#include "error.hpp"
#include "log.hpp"
#include "simulation.hpp"

namespace protogal {

void Simulation::declare(Parameters& p) {
  units_declare_params(p);
  GravityParams::declare(p);
  HydroParams::declare(p);
  Cooling::declare(p);
  MergingParams::declare(p);
  TimestepParams::declare(p);
  ConservationGuard::declare(p);
  TimeLine::declare(p);
  p.declare({.section = "InitialConditions", .key = "file", .type = ParamType::string,
             .doc = "GADGET-style HDF5 initial conditions (single file, or any piece of a multi-file set)"});
  p.declare({.section = "Output", .key = "directory", .type = ParamType::string, .default_value = "output",
             .doc = "folder for snapshots, statistics, timing and checkpoints"});
  p.declare({.section = "Output", .key = "basename", .type = ParamType::string, .default_value = "snap",
             .doc = "snapshot files are BASENAME_NNNN.hdf5"});
  p.declare({.section = "Output", .key = "file_per_process", .type = ParamType::boolean, .default_value = "false",
             .doc = "several processes: each writes its own particles as one file of a multi-file snapshot "
                    "(BASENAME_NNNN.R.hdf5, GADGET's NumFilesPerSnapshot = the number of processes), instead of rank 0 "
                    "writing them all to one file"});
  p.declare({.section = "Output", .key = "initial_snapshot", .type = ParamType::boolean, .default_value = "true",
             .doc = "write snapshot 0 at time_begin, with the initial forces and potentials"});
  p.declare({.section = "Statistics", .key = "delta_time", .type = ParamType::real, .default_value = "0",
             .unit = "internal time", .doc = "interval between rows of energy.csv (0: every top step)", .min = 0.0});
  p.declare({.section = "Restart", .key = "wall_interval_s", .type = ParamType::real, .default_value = "3600",
             .unit = "s", .doc = "wall-clock interval between checkpoints (0: only on a signal or stop)", .min = 0.0});
  p.declare({.section = "Processes", .key = "imbalance", .type = ParamType::real, .default_value = "0.1",
             .doc = "several processes: the domains are cut afresh, by each particle's measured work, at a "
                    "synchronisation point where the busiest process did more than (1 + this) times the mean work "
                    "of the last top step (0: at every one)",
             .min = 0.0});
  p.declare({.section = "Processes", .key = "records_per_round", .type = ParamType::integer, .default_value = "0",
             .doc = "several processes: particles that move to another process travel in rounds of at most this "
                    "many a process (256 bytes each), bounding the memory of a cut that moves most of them, as the "
                    "first does (0: an eighth of the process's particles, at least 4096)",
             .min = 0.0});
  p.declare({.section = "Restart", .key = "file_per_process", .type = ParamType::boolean, .default_value = "false",
             .doc = "several processes: each writes its own rows of a checkpoint (restart/pieces.K/piece.R.hdf5, "
                    "restart.hdf5 then holds the state and names them), instead of rank 0 writing them all to one "
                    "file; any number of processes resumes from either"});
  p.declare({.section = "Restart", .key = "wall_limit_s", .type = ParamType::real, .default_value = "0", .unit = "s",
             .doc = "stop with a checkpoint (exit status 3) before this much wall-clock time from the start has "
                    "passed: once the time so far, twice the longest step and twice the longest snapshot or checkpoint "
                    "write of this run would pass it (a batch job's time limit, as GADGET's TimeLimitCPU; 0: none)",
             .min = 0.0});
  p.declare({.section = "Restart", .key = "stop_after_steps", .type = ParamType::integer, .default_value = "0",
             .doc = "write a checkpoint and stop after this many steps (0: never); for tests and job limits",
             .min = 0.0});
}

namespace {
const ProcessGroup one_process;
}  // namespace

Simulation::Simulation(const Parameters& params) : Simulation(params, one_process) {}

Simulation::Simulation(const Parameters& params, const ProcessGroup& processes)
    : params_(params),
      processes_(processes),
      units_(units_from_params(params)),
      gravity_(GravityParams::from(params, units_.G)),
      ts_(TimestepParams::from(params)),
      cooling_(params, units_, params.real("Hydro", "gamma")),
      merging_(MergingParams::from(params)),
      outputs_(params.string("Output", "directory")) {
  out_dir_ = params.string("Output", "directory");
  basename_ = params.string("Output", "basename");
  stat_interval_ = params.real("Statistics", "delta_time");
  checkpoint_interval_ = params.real("Restart", "wall_interval_s");
  stop_after_steps_ = params.integer("Restart", "stop_after_steps");
  wall_limit_ = params.real("Restart", "wall_limit_s");
  imbalance_limit_ = params.real("Processes", "imbalance");
  records_per_round_ = size_t(params.integer("Processes", "records_per_round"));
  file_per_process_ = params.boolean("Output", "file_per_process");
  checkpoint_per_process_ = params.boolean("Restart", "file_per_process");
  wall_start_ = now_seconds();
  cpu_start_ = process_cpu_seconds();
  last_checkpoint_wall_ = wall_start_;
  if (!processes_.is_root()) outputs_.mute();
  std::filesystem::create_directories(out_dir_);
  // Only rank 0 writes files, so only it may take its own temporaries for an earlier run's.
  const int stale = processes_.is_root() ? remove_stale_temporaries(out_dir_) + remove_stale_temporaries(out_dir_ + "/restart") : 0;
  if (stale > 0) log::info(log::format("removed %d unfinished file(s) left in %s by an earlier run", stale, out_dir_.c_str()));
}

void Simulation::adopt_units(const UnitSystem& u, const Cosmology* cosmology) {
  units_ = u;
  gravity_ = Gravity(GravityParams::from(params_, units_.G));
  cooling_ = Cooling(params_, cooling_units(cosmology), params_.real("Hydro", "gamma"));
  std::optional<Background> background;
  if (cosmology) background.emplace(*cosmology, hubble_100_internal(units_));
  line_ = TimeLine(background, gravity_.params().softening, gravity_.params().softening_max_physical);
}

UnitSystem Simulation::cooling_units(const Cosmology* cosmology) const {
  if (!cosmology) return units_;
  // h-scaled internal units (lengths UnitLength/h, masses UnitMass/h) in physical cgs.
  UnitSystem u = units_;
  u.length_cm /= cosmology->hubble_param;
  u.mass_g /= cosmology->hubble_param;
  return u;
}

void Simulation::setup_hydro() {
  ParticleStore& p = snap_.particles;
  const size_t ng = p.count(type_gas);
  has_gas_ = ng > 0;
  hydro_ = HydroParams::from(params_);
  now_.resize(ng);
  hydro_acc_.assign(line_.comoving() ? ng : 0, Vec3::Zero());
}

double Simulation::read_initial_conditions() {
  const std::string ic = params_.string("InitialConditions", "file");
  {
    ScopedTimer t(timers_.io);
    if (processes_.size() == 1) {
      snap_ = read_snapshot(ic);
    } else {  // each process reads its share; keep_own_domain sends the particles to their owners
      SnapshotShare share = read_snapshot_share(ic, processes_.rank(), processes_.size());
      origin_.resize(share.snap.particles.size());
      for (size_t i = 0; i < origin_.size(); ++i) origin_[i] = share.whole_index(i);
      snap_ = std::move(share.snap);
    }
  }
  const SnapshotHeader& hd = snap_.header;
  const auto& fu = hd.units;
  UnitSystem units = units_;
  if (hd.units_in_file && params_.section_is_default("Units")) {
    // No Units section given: run in the units the initial conditions declare.
    units = fu;
    log::info(log::format("units from '%s': length %g cm, mass %g g, velocity %g cm/s, G = %.10g", ic.c_str(),
                          fu.length_cm, fu.mass_g, fu.velocity_cm_per_s, fu.G));
  } else if (hd.units_in_file) {
    auto differs = [](double a, double b) { return std::fabs(a - b) > 1e-6 * std::fabs(b); };
    if (differs(fu.length_cm, units_.length_cm) || differs(fu.mass_g, units_.mass_g) ||
        differs(fu.velocity_cm_per_s, units_.velocity_cm_per_s) || (hd.G_in_file && differs(fu.G, units_.G)))
      throw InputError(log::format(
          "'%s': its units (length %g cm, mass %g g, velocity %g cm/s, G = %g) differ from the Units section "
          "(length %g cm, mass %g g, velocity %g cm/s, G = %g); set the Units section to match the file",
          ic.c_str(), fu.length_cm, fu.mass_g, fu.velocity_cm_per_s, fu.G, units_.length_cm, units_.mass_g,
          units_.velocity_cm_per_s, units_.G));
  }
  const bool comoving = hd.comoving || hd.redshift > 0;
  if (comoving && !hd.has_cosmology)
    throw InputError(log::format("'%s': cosmological initial conditions (Redshift = %g) without a cosmology "
                                 "(Omega0, OmegaLambda, HubbleParam in /Header or /Parameters)",
                                 ic.c_str(), hd.redshift));
  adopt_units(units, comoving ? &hd.cosmology : nullptr);
  if (hd.box_size > 0) {
    // A periodic box: TreePM gravity; the SPH walks use the tree's nearest images.
    gravity_.set_periodic(hd.box_size);
    log::info(log::format("periodic box of side %g: TreePM gravity, mesh %d^3, r_s = %g, tree cut-off %g", hd.box_size,
                          gravity_.params().pm_mesh, gravity_.params().pm_split_cells * hd.box_size /
                          gravity_.params().pm_mesh, gravity_.params().pm_cutoff * gravity_.params().pm_split_cells *
                          hd.box_size / gravity_.params().pm_mesh));
  }
  const double t_begin = params_.real("TimeIntegration", "time_begin");
  if (!comoving) return t_begin;
  // TimeIntegration:time_begin is the starting scale factor (0: the file's redshift).
  const double a_file = 1 / (1 + hd.redshift);
  const double a0 = t_begin > 0 ? t_begin : a_file;
  if (std::fabs(a0 / a_file - 1) > 1e-6)
    log::warn(log::format("starting at a = %g although '%s' is at z = %g (a = %g)", a0, ic.c_str(), hd.redshift,
                          a_file));
  // GADGET's velocity variable v_pec / sqrt(a) to w = a^2 dx/dt = a v_pec.
  for (auto& v : snap_.particles.vel) v *= std::pow(a0, 1.5);
  const Cosmology& c = hd.cosmology;
  log::info(log::format("comoving integration: Omega0 = %g, OmegaLambda = %g, h = %g, from z = %g; %s", c.omega0,
                        c.omega_lambda, c.hubble_param, 1 / a0 - 1,
                        hd.box_size > 0 ? "periodic box" : "vacuum boundaries around the centre of mass"));
  return std::log(a0);
}

void Simulation::start() {
  const double t_begin = read_initial_conditions();
  ParticleStore& p = snap_.particles;
  gravity_.check_softening(p);
  setup_hydro();
  keep_own_domain();
  order_store_along_curve();
  const size_t ng = p.count(type_gas);
  for (size_t i = 0; i < ng; ++i)
    if (!(p.internal_energy[i] >= 0))
      throw InputError(log::format("'%s': gas particle ID %llu has a negative internal energy",
                                   params_.string("InitialConditions", "file").c_str(),
                                   static_cast<unsigned long long>(p.id[i])));
  snap_.header.units = units_;
  line_.plan(params_, t_begin);
  st_ = RunState{};
  st_.guard = ConservationGuard::from(params_, !merging_.enabled, processes_.is_root());
  st_.next_stat_time = line_.sync_times()[0];
  line_.begin_segment(ts_.max_step);

  std::vector<uint32_t> all(p.size());
  for (size_t i = 0; i < p.size(); ++i) all[i] = static_cast<uint32_t>(i);
  empty_steps(p.size(), 0);
  compute_forces(all, false);
  for (auto& b : p.time_bin) b = 0;
  outputs_.open(units_, has_gas_ ? cooling_.description() : "none", merging_.enabled);
  if (processes_.size() == 1) {
    for (size_t i = 0; i < ng; ++i) st_.gas_reference_mass += p.mass[i] / double(ng);
  } else if (has_gas_) {  // the mean over all processes' gas, summed in the order of one process
    const double n_all = double(processes_.sum(uint64_t(ng)));
    st_.gas_reference_mass = processes_.in_rank_order(0.0, [&](double s) {
      for (size_t i = 0; i < ng; ++i) s += p.mass[i] / n_all;
      return s;
    });
  }
  write_statistics(true);
  if (params_.boolean("Output", "initial_snapshot")) write_output();
  else st_.next_snapshot = 1;
  choose_bins(all);
  open_steps(all);
  const std::string cooling = has_gas_ ? cooling_.description() : "none";
  const size_t outputs = line_.sync_times().size() - 1;
  const int threads = thread_count();
  const std::string workers =
      log::format("%d thread%s", threads, threads == 1 ? "" : "s") +
      (processes_.size() > 1 ? log::format(" on each of %d processes", processes_.size()) : std::string());
  log::info(log::format("protogal-sim: %zu particles, %s, %zu outputs, top step %g, cooling: %s, %s",
                        total_particles(), line_.span(line_.sync_times().front()).c_str(), outputs,
                        line_.position().dt_top, cooling.c_str(), workers.c_str()));
  outputs_.progress().start(log::format("start: %zu particles (%zu gas), %s, %zu outputs, cooling: %s, %s",
                                        total_particles(), size_t(processes_.sum(uint64_t(ng))), line_.span(line_.sync_times().front()).c_str(), outputs,
                                        cooling.c_str(), workers.c_str()));
}

}  // namespace protogal
