#include "simulation.hpp"

#include <sys/resource.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <atomic>
#include <numeric>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "atomic_file.hpp"
#include "csv.hpp"
#include "error.hpp"
#include "log.hpp"
#include "softening.hpp"

namespace protogal {

std::atomic<int> g_stop_signal{0};

namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double process_cpu_seconds() {
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return r.ru_utime.tv_sec + 1e-6 * r.ru_utime.tv_usec + r.ru_stime.tv_sec + 1e-6 * r.ru_stime.tv_usec;
}

int thread_count() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

class ScopedTimer {
 public:
  explicit ScopedTimer(double& acc) : acc_(acc), t0_(now_seconds()) {}
  ~ScopedTimer() { acc_ += now_seconds() - t0_; }

 private:
  double& acc_;
  double t0_;
};

std::vector<double> read_output_list(const std::string& path) {
  std::vector<double> t;
  for (const NumberRow& r : read_number_rows(path, "Output:output_list")) {
    if (r.values.size() != 1)
      throw InputError("'" + path + "':" + std::to_string(r.line) + ": expected one time (or redshift) per line");
    t.push_back(r.values[0]);
  }
  return t;
}

}  // namespace

void Simulation::declare(Parameters& p) {
  units_declare_params(p);
  GravityParams::declare(p);
  HydroParams::declare(p);
  Cooling::declare(p);
  MergingParams::declare(p);
  TimestepParams::declare(p);
  p.declare({.section = "InitialConditions", .key = "file", .type = ParamType::string,
             .doc = "GADGET-style HDF5 initial conditions (single file, or any piece of a multi-file set)"});
  p.declare({.section = "TimeIntegration", .key = "time_begin", .type = ParamType::real, .default_value = "0",
             .unit = "internal time", .doc = "simulation time of the initial conditions"});
  p.declare({.section = "TimeIntegration", .key = "time_end", .type = ParamType::real, .unit = "internal time",
             .doc = "time at which the run stops (a final snapshot is written there)"});
  p.declare({.section = "Output", .key = "directory", .type = ParamType::string, .default_value = "output",
             .doc = "folder for snapshots, statistics, timing and checkpoints"});
  p.declare({.section = "Output", .key = "basename", .type = ParamType::string, .default_value = "snap",
             .doc = "snapshot files are BASENAME_NNNN.hdf5"});
  p.declare({.section = "Output", .key = "delta_time", .type = ParamType::real, .default_value = "0",
             .unit = "internal time", .doc = "interval between snapshots (0: only the first and last)", .min = 0.0});
  p.declare({.section = "Output", .key = "output_list", .type = ParamType::string, .default_value = "",
             .doc = "text file of output times, one per line ('#' comments); used with or instead of delta_time"});
  p.declare({.section = "Output", .key = "initial_snapshot", .type = ParamType::boolean, .default_value = "true",
             .doc = "write snapshot 0 at time_begin, with the initial forces and potentials"});
  p.declare({.section = "Statistics", .key = "delta_time", .type = ParamType::real, .default_value = "0",
             .unit = "internal time", .doc = "interval between rows of energy.csv (0: every top step)", .min = 0.0});
  p.declare({.section = "Restart", .key = "wall_interval_s", .type = ParamType::real, .default_value = "3600",
             .unit = "s", .doc = "wall-clock interval between checkpoints (0: only on a signal or stop)", .min = 0.0});
  p.declare({.section = "Restart", .key = "stop_after_steps", .type = ParamType::integer, .default_value = "0",
             .doc = "write a checkpoint and stop after this many steps (0: never); for tests and job limits",
             .min = 0.0});
}

Simulation::Simulation(const Parameters& params)
    : params_(params),
      units_(units_from_params(params)),
      gravity_(GravityParams::from(params, units_from_params(params).G)),
      ts_(TimestepParams::from(params)),
      cooling_(params, units_from_params(params), params.real("Hydro", "gamma")),
      merging_(MergingParams::from(params)) {
  out_dir_ = params.string("Output", "directory");
  basename_ = params.string("Output", "basename");
  stat_interval_ = params.real("Statistics", "delta_time");
  checkpoint_interval_ = params.real("Restart", "wall_interval_s");
  stop_after_steps_ = params.integer("Restart", "stop_after_steps");
  wall_start_ = now_seconds();
  cpu_start_ = process_cpu_seconds();
  last_checkpoint_wall_ = wall_start_;
  progress_.configure(out_dir_, false);
  std::filesystem::create_directories(out_dir_);
}

double Simulation::wall_seconds() const { return st_.wall_before + now_seconds() - wall_start_; }
double Simulation::cpu_seconds() const { return st_.cpu_before + process_cpu_seconds() - cpu_start_; }

double Simulation::time() const {
  if (st_.segment + 1 >= int(sync_times_.size())) return sync_times_.back();
  const double t0 = sync_times_[st_.segment];
  if (st_.tick == st_.top_steps * bin_ticks(0)) return sync_times_[st_.segment + 1];
  return t0 + double(st_.tick) * std::ldexp(st_.dt_top, -kMaxBin);
}

void Simulation::setup_sync_times(double t_begin) {
  double t_end = params_.real("TimeIntegration", "time_end");
  if (comoving_) {
    if (!(t_end > 0))
      throw InputError(log::format("TimeIntegration:time_end (%g) is the final scale factor in comoving runs and must "
                                   "be > 0", t_end));
    t_end = std::log(t_end);
  }
  if (!(t_end > t_begin))
    throw InputError(comoving_ ? log::format("TimeIntegration:time_end (a = %g) must be later than the start (a = %g)",
                                             std::exp(t_end), std::exp(t_begin))
                               : log::format("TimeIntegration:time_end (%g) must be later than time_begin (%g)", t_end,
                                             t_begin));
  // The end itself is always written, so an output listed there (z = 0 of a run to a = 1) is no extra.
  const double end_tolerance = 1e-12 * std::max(1.0, std::fabs(t_end));
  auto before_end = [&](double t) { return t < t_end - end_tolerance; };
  std::vector<double> outputs;
  const double dt_out = params_.real("Output", "delta_time");
  if (dt_out > 0)
    for (long k = 1; before_end(t_begin + k * dt_out); ++k) outputs.push_back(t_begin + k * dt_out);
  const std::string list = params_.string("Output", "output_list");
  if (!list.empty()) {
    for (double v : read_output_list(list)) {
      // Comoving runs list redshifts, one a line.
      if (comoving_ && !(v > -1))
        throw InputError(log::format("'%s': redshift %g is not > -1", list.c_str(), v));
      const double t = comoving_ ? -std::log1p(v) : v;
      if (t > t_begin && before_end(t)) outputs.push_back(t);
      else if (!(t > t_begin) || t > t_end + end_tolerance)
        log::warn(log::format("output %s %g in '%s' is outside the run; ignored", comoving_ ? "redshift" : "time", v,
                              list.c_str()));
    }
  }
  std::sort(outputs.begin(), outputs.end());
  sync_times_ = {t_begin};
  for (double t : outputs)
    if (t - sync_times_.back() > 1e-12 * std::max(1.0, std::fabs(t))) sync_times_.push_back(t);
  if (t_end - sync_times_.back() <= end_tolerance) sync_times_.back() = t_end;
  else sync_times_.push_back(t_end);
}

void Simulation::begin_segment() {
  const double len = sync_times_[st_.segment + 1] - sync_times_[st_.segment];
  st_.top_steps = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(len / ts_.max_step * (1 - 1e-12))));
  st_.dt_top = len / double(st_.top_steps);
  st_.tick = 0;
  integrals_.clear();
  recent_integrals_.fill({-1, nullptr});
}

const Simulation::Integrals& Simulation::integrals_to(double tick) {
  const auto key = static_cast<int64_t>(2 * tick);
  // Look-ups repeat a few keys (each time bin's step boundaries) thousands of times per
  // step: a small direct-mapped memo in front of the map (whose elements never move).
  auto& recent = recent_integrals_[static_cast<uint64_t>(key) % recent_integrals_.size()];
  if (recent.second && recent.first == key) return *recent.second;
  auto it = integrals_.find(key);
  if (it == integrals_.end()) {
    const double t0 = sync_times_[st_.segment], t = t0 + tick * std::ldexp(st_.dt_top, -kMaxBin);
    const Background& bg = *background_;
    it = integrals_.emplace(key, Integrals{bg.drift_factor(t0, t), bg.gravity_kick_factor(t0, t),
                                           bg.hydro_kick_factor(t0, t)}).first;
  }
  recent = {key, &it->second};
  return it->second;
}

double Simulation::drift_factor(int64_t t0, int64_t t1) {
  if (!comoving_) return double(t1 - t0) * std::ldexp(st_.dt_top, -kMaxBin);
  return integrals_to(double(t1)).drift - integrals_to(double(t0)).drift;
}

Simulation::KickFactors Simulation::kick_factors(double tick0, double tick1) {
  if (!comoving_) {
    const double dt = (tick1 - tick0) * std::ldexp(st_.dt_top, -kMaxBin);
    return {dt, dt};
  }
  const Integrals &a = integrals_to(tick0), &b = integrals_to(tick1);
  return {b.gravity - a.gravity, b.hydro - a.hydro};
}

double Simulation::apply_kick(uint32_t i, const KickFactors& f) {
  ParticleStore& p = snap_.particles;
  p.vel[i] += f.gravity * p.acc[i];
  if (p.type[i] != type_gas) return 0;
  // Comoving: the hydrodynamic part is kicked with int dt, not int dt/a.
  if (comoving_) p.vel[i] += (f.hydro - f.gravity) * hydro_acc_[i];
  return kick_internal_energy(i, f.hydro);
}

void Simulation::kick(uint32_t i, double tick0, double tick1) { st_.radiated += apply_kick(i, kick_factors(tick0, tick1)); }

template <class Ticks>
void Simulation::kick_all(const std::vector<uint32_t>& which, Ticks&& ticks) {
  // The factors first, serially (they fill the cache of integrals), then the kicks in
  // parallel; the radiated energy is summed in list order, whatever the thread count.
  std::vector<KickFactors> factors(which.size());
  for (size_t k = 0; k < which.size(); ++k) {
    const auto [t0, t1] = ticks(which[k]);
    factors[k] = kick_factors(t0, t1);
  }
  std::vector<double> radiated(which.size());
  {
    ScopedTimer t(timers_.kicks);
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < which.size(); ++k) radiated[k] = apply_kick(which[k], factors[k]);
  }
  for (double r : radiated) st_.radiated += r;
}

void Simulation::set_frame() {
  if (!comoving_) return;
  const double a = scale_factor(), H = background_->hubble(a);
  std::array<double, num_types> eps = softening_comoving_;
  const auto& cap = gravity_.params().softening_max_physical;
  for (int t = 0; t < num_types; ++t)
    if (cap[t] > 0) eps[t] = std::min(eps[t], cap[t] / a);
  gravity_.set_softening(eps);
  hydro_.gas_softening = eps[type_gas];
  hydro_.scale_factor = merging_.scale_factor = a;
  hydro_.hubble = merging_.hubble = H;
  cooling_.set_redshift(1 / a - 1);
}

UnitSystem Simulation::cooling_units() const {
  if (!comoving_) return units_;
  // h-scaled internal units (lengths UnitLength/h, masses UnitMass/h) in physical cgs.
  const double h = background_->cosmology().hubble_param;
  UnitSystem u = units_;
  u.length_cm /= h;
  u.mass_g /= h;
  return u;
}

void Simulation::setup_comoving(const std::string& ic) {
  const SnapshotHeader& hd = snap_.header;
  if (!hd.has_cosmology)
    throw InputError(log::format("'%s': cosmological initial conditions (Redshift = %g) without a cosmology "
                                 "(Omega0, OmegaLambda, HubbleParam in /Header or /Parameters)",
                                 ic.c_str(), hd.redshift));
  comoving_ = true;
  background_.emplace(hd.cosmology, hubble_100_internal(units_));
  softening_comoving_ = GravityParams::from(params_, units_.G).softening;
  adopt_units(units_);  // the cooling module needs the h factors taken out
}

void Simulation::adopt_units(const UnitSystem& u) {
  units_ = u;
  gravity_ = Gravity(GravityParams::from(params_, units_.G));
  cooling_ = Cooling(params_, cooling_units(), params_.real("Hydro", "gamma"));
}

void Simulation::setup_hydro() {
  ParticleStore& p = snap_.particles;
  const size_t ng = p.count(type_gas);
  has_gas_ = ng > 0;
  hydro_ = HydroParams::from(params_, gravity_.params().softening[type_gas]);
  now_.resize(ng);
  hydro_acc_.assign(comoving_ ? ng : 0, Vec3::Zero());
}

void Simulation::predict_gas() {
  // Gas state at the current tick: a particle between kicks moves on with its last
  // acceleration and du/dt from the middle of its step, and its density and h follow
  // the last velocity divergence (as in GADGET-2's drift of SPH quantities).
  ParticleStore& p = snap_.particles;
  const size_t ng = p.count(type_gas);
  const double dt_tick = std::ldexp(st_.dt_top, -kMaxBin);
  if (comoving_) {
    // The same with the comoving factors; the comoving density also follows the expansion,
    // rho_c = a^3 rho: div (physical, Hubble flow included) minus 3 dln a.
    // The factors serially (they fill the cache of integrals), the prediction in parallel.
    std::vector<std::array<double, 3>> factors(ng);  // gravity and hydro kicks from mid-step, hydro from the step's start
    const Integrals now = integrals_to(double(st_.tick));
    for (size_t i = 0; i < ng; ++i) {
      const Integrals& mid = integrals_to(0.5 * double(step_begin_[i] + step_end_[i]));
      factors[i] = {now.gravity - mid.gravity, now.hydro - mid.hydro, now.hydro - integrals_to(double(step_begin_[i])).hydro};
    }
    const double t_now = double(st_.tick) * dt_tick;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < ng; ++i) {
      const auto [kg, kh, kh_begin] = factors[i];
      now_.v[i] = p.vel[i] + kg * p.acc[i] + (kh - kg) * hydro_acc_[i];
      now_.u[i] = std::max(0.0, p.internal_energy[i] + kh * p.internal_energy_rate[i]);
      const double div = p.velocity_divergence[i] * kh_begin - 3 * (t_now - double(step_begin_[i]) * dt_tick);
      now_.rho[i] = p.density[i] * std::exp(-div);
      now_.h[i] = p.smoothing_length[i] * std::exp(div / 3);
      now_.omega[i] = p.grad_h_omega[i];
    }
    return;
  }
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < ng; ++i) {
    const double since_mid = (double(st_.tick) - 0.5 * double(step_begin_[i] + step_end_[i])) * dt_tick;
    const double since_begin = double(st_.tick - step_begin_[i]) * dt_tick;
    now_.v[i] = p.vel[i] + since_mid * p.acc[i];
    now_.u[i] = std::max(0.0, p.internal_energy[i] + since_mid * p.internal_energy_rate[i]);
    const double div = p.velocity_divergence[i] * since_begin;
    now_.rho[i] = p.density[i] * std::exp(-div);
    now_.h[i] = p.smoothing_length[i] * std::exp(div / 3);
    now_.omega[i] = p.grad_h_omega[i];
  }
}

void Simulation::compute_forces(const std::vector<uint32_t>& which, bool use_old_acc) {
  ParticleStore& p = snap_.particles;
  set_frame();
  {
    ScopedTimer t(timers_.tree);
    gravity_.build_tree(p);
  }
  std::vector<uint32_t> gas;
  if (has_gas_) {
    for (uint32_t i : which)
      if (p.type[i] == type_gas) gas.push_back(i);
    ScopedTimer t(timers_.density);
    predict_gas();
    const HydroStats hs = sph_density(p, gravity_.mutable_tree(), gas, hydro_, now_);
    if (hs.not_converged > 0)
      log::warn(log::format("t = %g: smoothing-length iteration did not converge for %llu particles", time(),
                            static_cast<unsigned long long>(hs.not_converged)));
    now_.update_eos(p, hydro_);
  }
  {
    ScopedTimer t(timers_.walk);
    if (gravity_.params().enabled) {
      const GravityStats s = gravity_.compute(p, which, use_old_acc);
      interactions_ += s.node_interactions + s.particle_interactions;
      if (comoving_) {
        // Vacuum boundaries: the particles' comoving force plus (4 pi G / 3) rho_mean x, which
        // takes out the pull of the uniform background the isolated region stands in. x is
        // taken from the centre of mass, where the region's own Hubble flow is centred, so
        // the term sums to zero and momentum is conserved (docs/physics.md#comoving-runs).
        const double c = 0.5 * background_->cosmology().omega0 * background_->H0() * background_->H0();
        const Vec3 centre = p.centre_of_mass();
        for (uint32_t i : which) p.acc[i] += c * (p.pos[i] - centre);
      }
    } else {
      for (uint32_t i : which) {
        p.acc[i] = Vec3::Zero();
        p.pot[i] = 0;
      }
    }
  }
  if (has_gas_) {
    ScopedTimer t(timers_.hydro);
    sph_forces(p, gravity_.tree(), gas, hydro_, now_, &neighbours_, comoving_ ? &hydro_acc_ : nullptr);
    active_gas_ = gas;
  }
}

int Simulation::wanted_bin(uint32_t i) const {
  if (!ts_.individual_steps) return 0;
  const ParticleStore& p = snap_.particles;
  // Physical criteria; comoving runs then step in ln a (dln a = H dt), with the frame of
  // this force computation: r'' = (g/a + a_hydro) / a where g = acc - a_hydro. Static
  // runs have a = 1 and step in time.
  const double a = hydro_.scale_factor;
  const double eps = a * gravity_.params().softening[p.softening_class[i]];
  Vec3 acc = p.acc[i] / (a * a);
  if (comoving_ && p.type[i] == type_gas) acc += hydro_acc_[i] * (1 / a - 1 / (a * a));
  // Without gravity there is no softening scale: gas steps follow the Courant condition alone.
  double dt = gravity_.params().enabled ? acceleration_timestep(ts_.eta, eps, acc.norm()) : HUGE_VAL;
  if (p.type[i] == type_gas) {
    dt = std::min(dt, a * sph_courant_timestep(p, i, hydro_));
    if (cooling_.timestep_factor() > 0)
      dt = std::min(dt, cooling_.timestep_factor() * cooling_.cooling_time(p.internal_energy[i], p.density[i] / (a * a * a)));
  }
  return bin_for_step(comoving_ ? dt * hydro_.hubble : dt, st_.dt_top);
}

void Simulation::assign_bins_and_open(const std::vector<uint32_t>& which) {
  ParticleStore& p = snap_.particles;
  for (uint32_t i : which) p.time_bin[i] = static_cast<int8_t>(wanted_bin(i));
  if (has_gas_ && ts_.individual_steps) limit_timesteps();
  for (uint32_t i : which) {
    const int bin = aligned_bin(p.time_bin[i], st_.tick);
    p.time_bin[i] = static_cast<int8_t>(bin);
    step_begin_[i] = st_.tick;
    step_end_[i] = st_.tick + bin_ticks(bin);
  }
  kick_all(which, [&](uint32_t i) {
    return std::pair{double(st_.tick), double(st_.tick) + 0.5 * double(bin_ticks(p.time_bin[i]))};
  });
}

double Simulation::kick_internal_energy(uint32_t i, double dt) {
  ParticleStore& p = snap_.particles;
  if (cooling_.enabled() && dt > 0) {
    // Radiative losses over the half step, exactly, with du/dt from hydrodynamics held fixed.
    const double adiabatic = p.internal_energy[i] + dt * p.internal_energy_rate[i];
    const double a = hydro_.scale_factor;  // cooling sees the physical density (a = 1 when static)
    p.internal_energy[i] = cooling_.kick(p.internal_energy[i], p.density[i] / (a * a * a), dt, p.internal_energy_rate[i]);
    return p.mass[i] * (adiabatic - p.internal_energy[i]);
  }
  // Never remove more than half of u in one kick: a strongly expanding particle would
  // otherwise overshoot to negative energy on its half-step (GADGET-2 does the same).
  p.internal_energy[i] = std::max(p.internal_energy[i] + dt * p.internal_energy_rate[i], 0.5 * p.internal_energy[i]);
  return 0;
}

bool Simulation::merge_step(std::vector<uint32_t>& active) {
  ParticleStore& p = snap_.particles;
  std::vector<uint8_t> drop;
  std::vector<MergeRecord> records;
  {
    ScopedTimer t(timers_.merging);
    records = merge_gas(p, gravity_.tree(), merging_, gravity_.params().softening[type_gas], st_.gas_reference_mass,
                        [&](double u) { return cooling_.temperature(u); }, drop);
    if (records.empty()) return false;
    for (const MergeRecord& r : records) {
      const std::string row = csv_row({time(), double(r.survivor), double(r.absorbed), r.survivor_mass,
                                       r.absorbed_mass, r.kinetic_to_heat, r.spin_lost});
      merges_ << row;
      st_.merges_bytes += row.size();
    }
    merges_.flush();
    st_.merges += records.size();
    // Compaction, in this one place: the store and the per-particle step ticks.
    size_t w = 0;
    for (size_t i = 0; i < drop.size(); ++i)
      if (!drop[i]) {
        step_begin_[w] = step_begin_[i];
        step_end_[w] = step_end_[i];
        ++w;
      }
    step_begin_.resize(w);
    step_end_.resize(w);
    p.remove_marked(drop);
    now_.resize(p.count(type_gas));
    has_gas_ = p.count(type_gas) > 0;
  }
  // Every particle is synchronised here: recompute densities (the neighbours of merged
  // particles change) and forces for the new configuration before the opening kicks.
  active.resize(p.size());
  std::iota(active.begin(), active.end(), 0u);
  compute_forces(active, true);
  return true;
}

void Simulation::limit_timesteps() {
  // Saitoh & Makino (2009): a gas particle's neighbours may take steps at most
  // 2^max_level_difference longer. Active particles adopt that limit from their
  // neighbours' wanted bins; sleeping neighbours with longer steps are woken up: their step
  // is cut to end at the next boundary of the allowed length, and their opening kick is
  // corrected to the shorter step. The neighbour lists come from this step's force loop.
  // Every bin is read before any is raised and the rest are maxima, so the result does not
  // depend on the order or the number of threads.
  ParticleStore& p = snap_.particles;
  const int d = hydro_.max_level_difference;
  const size_t n_gas = p.count(type_gas);
  const std::vector<int8_t> wanted(p.time_bin.begin(), p.time_bin.begin() + n_gas);
  const auto n_active = static_cast<int64_t>(active_gas_.size());
#pragma omp parallel for schedule(dynamic, 64)
  for (int64_t a = 0; a < n_active; ++a) {
    const uint32_t i = active_gas_[a];
    int bin = wanted[i];
    for (uint32_t j : neighbours_[a]) bin = std::max(bin, int(wanted[j]) - d);
    p.time_bin[i] = static_cast<int8_t>(std::min(bin, kMaxBin));
  }
  std::vector<int8_t> required(n_gas, -1);
#pragma omp parallel for schedule(dynamic, 64)
  for (int64_t a = 0; a < n_active; ++a) {
    const int allowed = std::max(0, int(p.time_bin[active_gas_[a]]) - d);
    for (uint32_t j : neighbours_[a]) {
      if (step_end_[j] == st_.tick || p.time_bin[j] >= allowed) continue;  // active, or short enough
      std::atomic_ref<int8_t> r(required[j]);
      int8_t seen = r.load(std::memory_order_relaxed);
      while (seen < allowed && !r.compare_exchange_weak(seen, int8_t(allowed), std::memory_order_relaxed)) {}
    }
  }
  for (size_t j = 0; j < required.size(); ++j) {
    if (required[j] < 0) continue;
    const int64_t len = bin_ticks(required[j]);
    const int64_t new_end = (st_.tick / len + 1) * len;
    if (new_end >= step_end_[j]) continue;
    // Take back the part of the opening kick beyond the new mid-step (a negative kick).
    kick(uint32_t(j), 0.5 * double(step_begin_[j] + step_end_[j]), 0.5 * double(step_begin_[j] + new_end));
    step_end_[j] = new_end;
    p.time_bin[j] = required[j];
    ++woken_;
  }
}

void Simulation::start() {
  const std::string ic = params_.string("InitialConditions", "file");
  {
    ScopedTimer t(timers_.io);
    snap_ = read_snapshot(ic);
  }
  ParticleStore& p = snap_.particles;
  const auto& fu = snap_.header.units;
  if (snap_.header.units_in_file && params_.section_is_default("Units")) {
    // No Units section given: run in the units the initial conditions declare.
    adopt_units(fu);
    log::info(log::format("units from '%s': length %g cm, mass %g g, velocity %g cm/s, G = %.10g", ic.c_str(),
                          units_.length_cm, units_.mass_g, units_.velocity_cm_per_s, units_.G));
  } else if (snap_.header.units_in_file) {
    auto differs = [](double a, double b) { return std::fabs(a - b) > 1e-6 * std::fabs(b); };
    if (differs(fu.length_cm, units_.length_cm) || differs(fu.mass_g, units_.mass_g) ||
        differs(fu.velocity_cm_per_s, units_.velocity_cm_per_s) || (snap_.header.G_in_file && differs(fu.G, units_.G)))
      throw InputError(log::format(
          "'%s': its units (length %g cm, mass %g g, velocity %g cm/s, G = %g) differ from the Units section "
          "(length %g cm, mass %g g, velocity %g cm/s, G = %g); set the Units section to match the file",
          ic.c_str(), fu.length_cm, fu.mass_g, fu.velocity_cm_per_s, fu.G, units_.length_cm, units_.mass_g,
          units_.velocity_cm_per_s, units_.G));
  }
  double t_begin = params_.real("TimeIntegration", "time_begin");
  if (snap_.header.comoving || snap_.header.redshift > 0) {
    setup_comoving(ic);
    // TimeIntegration:time_begin is the starting scale factor (0: the file's redshift).
    const double a_file = 1 / (1 + snap_.header.redshift);
    const double a0 = t_begin > 0 ? t_begin : a_file;
    if (std::fabs(a0 / a_file - 1) > 1e-6)
      log::warn(log::format("starting at a = %g although '%s' is at z = %g (a = %g)", a0, ic.c_str(),
                            snap_.header.redshift, a_file));
    // GADGET's velocity variable v_pec / sqrt(a) to w = a^2 dx/dt = a v_pec.
    for (auto& v : p.vel) v *= std::pow(a0, 1.5);
    t_begin = std::log(a0);
    const Cosmology& c = background_->cosmology();
    log::info(log::format("comoving integration: Omega0 = %g, OmegaLambda = %g, h = %g, from z = %g; "
                          "vacuum boundaries around the centre of mass", c.omega0, c.omega_lambda, c.hubble_param, 1 / a0 - 1));
  }
  gravity_.check_softening(p);
  setup_hydro();
  for (size_t i = 0; i < p.count(type_gas); ++i)
    if (!(p.internal_energy[i] >= 0))
      throw InputError(log::format("'%s': gas particle ID %llu has a negative internal energy", ic.c_str(),
                                   static_cast<unsigned long long>(p.id[i])));
  snap_.header.units = units_;
  setup_sync_times(t_begin);
  st_ = RunState{};
  st_.next_stat_time = sync_times_[0];
  begin_segment();

  std::vector<uint32_t> all(p.size());
  for (size_t i = 0; i < p.size(); ++i) all[i] = static_cast<uint32_t>(i);
  step_begin_.assign(p.size(), 0);
  step_end_.assign(p.size(), 0);
  compute_forces(all, false);
  for (auto& b : p.time_bin) b = 0;
  energy_.open(out_dir_ + "/energy.csv", units_, 0, false, has_gas_ ? cooling_.description() : "none");
  timesteps_.open(out_dir_ + "/timesteps.csv", std::ios::trunc);
  const std::string head = csv_header({"one row per step; time in internal units, wall_s in seconds"},
                                      {"step", "time", "dt", "active", "interactions", "wall_s"});
  timesteps_ << head;
  st_.timesteps_bytes = head.size();
  for (size_t i = 0; i < p.count(type_gas); ++i) st_.gas_reference_mass += p.mass[i] / double(p.count(type_gas));
  if (merging_.enabled) {
    merges_.open(out_dir_ + "/merges.csv", std::ios::trunc);
    const std::string mh = csv_header(
        {"gas particle merges: the survivor keeps its ID and absorbs the other; masses before the merge; "
         "internal units (kinetic_to_heat: energy of the relative motion, heat or lost; spin_lost: |L| about the "
         "pair's centre of mass)"},
        {"time", "survivor_id", "absorbed_id", "survivor_mass", "absorbed_mass", "kinetic_to_heat", "spin_lost"});
    merges_ << mh;
    st_.merges_bytes = mh.size();
  }
  write_statistics(true);
  if (params_.boolean("Output", "initial_snapshot")) write_output();
  else st_.next_snapshot = 1;
  assign_bins_and_open(all);
  if (has_gas_) log::info("cooling: " + cooling_.description());
  log::info(log::format("protogal-sim: %zu particles, %s = %g .. %g, %zu outputs, top step %g, %d threads", p.size(),
                        comoving_ ? "ln a" : "t", sync_times_.front(), sync_times_.back(), sync_times_.size() - 1, st_.dt_top,
                        thread_count()));
  progress_.start(log::format("start: %zu particles (%zu gas), %s, %zu outputs, cooling: %s, %d threads", p.size(),
                              p.count(type_gas), time_line(sync_times_.front()).c_str(), sync_times_.size() - 1,
                              has_gas_ ? cooling_.description().c_str() : "none", thread_count()));
}

bool Simulation::do_step() {
  ParticleStore& p = snap_.particles;
  const size_t n = p.size();
  const double dt_tick = std::ldexp(st_.dt_top, -kMaxBin);
  const int64_t next = *std::min_element(step_end_.begin(), step_end_.end());  // the next step to end
  const int64_t next_tick_gap = next - st_.tick;
  const double dt_drift = drift_factor(st_.tick, next);
  std::vector<uint32_t> active;
  {
    ScopedTimer t(timers_.integrate);
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; ++i) p.pos[i] += dt_drift * p.vel[i];
    st_.tick = next;
    for (size_t i = 0; i < n; ++i)
      if (step_end_[i] == next) active.push_back(static_cast<uint32_t>(i));
  }
  const uint64_t before = interactions_;
  last_active_ = active.size();
  compute_forces(active, true);
  ++st_.step;
  {
    ScopedTimer t(timers_.integrate);
    kick_all(active, [&](uint32_t i) { return std::pair{0.5 * double(step_begin_[i] + step_end_[i]), double(step_end_[i])}; });
  }
  const std::string row = csv_row({double(st_.step), time(), double(next_tick_gap) * dt_tick, double(active.size()),
                                   double(interactions_ - before), wall_seconds()});
  timesteps_ << row;
  st_.timesteps_bytes += row.size();

  const bool full_sync = st_.tick % bin_ticks(0) == 0;
  if (full_sync) {
    const bool segment_end = st_.tick == st_.top_steps * bin_ticks(0);
    write_statistics(segment_end);
    if (segment_end) {
      write_output();
      ++st_.segment;
      if (st_.segment + 1 >= int(sync_times_.size())) return false;
      begin_segment();
      std::fill(step_begin_.begin(), step_begin_.end(), 0);
      std::fill(step_end_.begin(), step_end_.end(), 0);
    }
    if (merging_.enabled && has_gas_) merge_step(active);
  }
  {
    ScopedTimer t(timers_.integrate);
    assign_bins_and_open(active);
  }
  progress_line(false);
  return true;
}

void Simulation::write_statistics(bool force) {
  const double t = time();
  const double tol = 1e-12 * std::max(1.0, std::fabs(t));
  const bool due = force || stat_interval_ <= 0 || t >= st_.next_stat_time - tol;
  // Comoving runs integrate the Layzer-Irvine term at every full synchronisation point.
  if (!due && !comoving_) return;
  ScopedTimer timer(timers_.stats);
  const ParticleStore& p = snap_.particles;
  GlobalStats s = compute_global_stats(p);
  s.radiated = st_.radiated;
  if (comoving_) {
    // Peculiar energies, physical: K = sum m (w/a)^2 / 2, W = (1/2 sum m phi_c - Omega0 H0^2/4
    // sum m x^2) / a (the second term is the background's potential). They obey
    // d(K + W + U)/dt + H (2K + W + 3 (gamma - 1) U) = -cooling (Layzer-Irvine with gas).
    const double a = scale_factor(), H0 = background_->H0();
    double mx2 = 0;
    for (size_t i = 0; i < p.size(); ++i) mx2 += p.mass[i] * (p.pos[i] - s.centre_of_mass).squaredNorm();
    s.kinetic /= a * a;
    s.potential = (s.potential - 0.25 * background_->cosmology().omega0 * H0 * H0 * mx2) / a;
    s.scale_factor = a;
    const double integrand = 2 * s.kinetic + s.potential + 3 * (hydro_.gamma - 1) * s.thermal;
    if (st_.li_started) st_.li_integral += 0.5 * (integrand + st_.li_last_integrand) * (t - st_.li_last_time);
    st_.li_started = true;
    st_.li_last_integrand = integrand;
    st_.li_last_time = t;
    s.layzer_irvine = st_.li_integral;
  }
  if (!due) return;
  int lo = kMaxBin, hi = 0;
  std::vector<char> used(kMaxBin + 1, 0);
  for (auto b : p.time_bin) used[std::max<int>(0, b)] = 1;
  for (int b = 0; b <= kMaxBin; ++b)
    if (used[b]) { s.levels++; lo = std::min(lo, b); hi = std::max(hi, b); }
  s.dt_min = std::ldexp(st_.dt_top, -hi);
  energy_.write(t, s, wall_seconds());
  st_.energy_bytes = energy_.bytes();
  if (stat_interval_ > 0)
    while (st_.next_stat_time <= t + tol) st_.next_stat_time += stat_interval_;
}

void Simulation::write_output() {
  ScopedTimer t(timers_.io);
  ParticleStore& p = snap_.particles;
  std::vector<Vec3> w;
  if (comoving_) {
    const double a = scale_factor();
    snap_.header.time = a;
    snap_.header.redshift = 1 / a - 1;
    snap_.header.comoving = true;
    w = p.vel;  // the file gets GADGET's v_pec / sqrt(a) = w / a^1.5; the run keeps w
    for (auto& v : p.vel) v /= std::pow(a, 1.5);
  } else {
    snap_.header.time = time();
  }
  const std::string path = log::format("%s/%s_%04d.hdf5", out_dir_.c_str(), basename_.c_str(), st_.next_snapshot);
  write_snapshot(path, snap_, &params_);
  if (comoving_) p.vel = std::move(w);
  if (comoving_) log::info(log::format("z = %.4f: wrote %s", snap_.header.redshift, path.c_str()));
  else log::info(log::format("t = %.6g: wrote %s", snap_.header.time, path.c_str()));
  ++st_.next_snapshot;
}

std::string Simulation::when(double t) const {
  return comoving_ ? log::format("z = %.4g", std::exp(-t) - 1) : log::format("t = %.6g", t);
}

std::string Simulation::time_line(double t) const {
  return when(t) + " -> " + (comoving_ ? log::format("%.4g", std::exp(-sync_times_.back()) - 1)
                                       : log::format("%.6g", sync_times_.back()));
}

void Simulation::progress_line(bool force) {
  // Comoving runs count the fraction in a, not ln a: the work per unit ln a grows as
  // structure forms, and a is the better clock for the time left (measured on run A).
  auto clock = [&](double t) { return comoving_ ? std::exp(t) : t; };
  const double t = time(), t0 = clock(sync_times_.front()), t1 = clock(sync_times_.back());
  progress_.update(now_seconds(), wall_seconds(), time_line(t), (clock(t) - t0) / (t1 - t0),
                   log::format("step %llu, active %zu / %zu", static_cast<unsigned long long>(st_.step), last_active_,
                               snap_.particles.size()),
                   force);
}

int Simulation::run() {
  while (true) {
    const bool more = do_step();
    if (!more) break;
    const bool signalled = g_stop_signal.load() != 0;
    const bool stop_now = stop_after_steps_ > 0 && st_.step >= uint64_t(stop_after_steps_);
    const bool periodic = checkpoint_interval_ > 0 && now_seconds() - last_checkpoint_wall_ > checkpoint_interval_;
    if (signalled || stop_now || periodic) {
      write_checkpoint();
      last_checkpoint_wall_ = now_seconds();
      if (signalled || stop_now) {
        log::info(log::format("stopped at t = %.6g after step %llu%s; resume with --restart", time(),
                              static_cast<unsigned long long>(st_.step), signalled ? " (signal)" : ""));
        write_timing();
        return 3;
      }
    }
  }
  write_timing();
  progress_.finish(log::format("done at %s: %llu steps, wall %.1f s, cpu %.1f s", when(time()).c_str(),
                               static_cast<unsigned long long>(st_.step), wall_seconds(), cpu_seconds()));
  return 0;
}

void Simulation::write_timing() const {
  const double wall = wall_seconds();
  const double cpu = cpu_seconds();
  CsvTable t;
  t.comments = {"where the wall-clock time of this run went (seconds); cpu_s is process CPU time (all threads); "
                "kicks_cooling_s (velocity and internal-energy kicks, radiative cooling included) is part of integrate_s",
                log::format("interactions: %llu", static_cast<unsigned long long>(interactions_))};
  t.columns = {"wall_s", "cpu_s", "tree_s", "gravity_walk_s", "sph_density_s", "sph_force_s", "integrate_s",
               "statistics_s", "io_s", "steps", "woken", "merging_s", "merges", "kicks_cooling_s"};
  t.rows = {{wall, cpu, timers_.tree, timers_.walk, timers_.density, timers_.hydro, timers_.integrate, timers_.stats,
             timers_.io, double(st_.step), double(woken_), timers_.merging, double(st_.merges), timers_.kicks}};
  write_csv(out_dir_ + "/timing.csv", t);
  log::info(log::format("wall %.2f s, cpu %.2f s: tree %.1f%%, gravity walk %.1f%%, SPH density %.1f%%, "
                        "SPH forces %.1f%%, integration %.1f%% (kicks and cooling %.1f%%), merging %.1f%%, I/O %.1f%%",
                        wall, cpu, 100 * timers_.tree / wall, 100 * timers_.walk / wall, 100 * timers_.density / wall,
                        100 * timers_.hydro / wall, 100 * timers_.integrate / wall, 100 * timers_.kicks / wall,
                        100 * timers_.merging / wall, 100 * timers_.io / wall));
}

}  // namespace protogal
