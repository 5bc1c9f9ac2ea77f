#include "simulation.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <numeric>

#include "clock.hpp"
#include "domain.hpp"
#include "log.hpp"
#include "periodic.hpp"

namespace protogal {

std::atomic<int> g_stop_signal{0};
std::atomic<int> g_checkpoint_signal{0};

double Simulation::wall_seconds() const { return st_.wall_before + now_seconds() - wall_start_; }
double Simulation::cpu_seconds() const { return st_.cpu_before + process_cpu_seconds() - cpu_start_; }

std::vector<Simulation::StepFactors> Simulation::step_factors(size_t n) {
  std::vector<StepFactors> steps;  // sorted by (begin, end)
  int64_t last_begin = -1, last_end = -1;
  for (size_t i = 0; i < n; ++i) {
    const int64_t begin = step_begin(i), end = step_end_[i];
    if (begin == last_begin && end == last_end) continue;  // neighbours along the curve mostly share a step
    last_begin = begin;
    last_end = end;
    const auto at = std::lower_bound(steps.begin(), steps.end(), std::pair{begin, end}, StepFactors::before);
    if (at == steps.end() || at->begin != begin || at->end != end) steps.insert(at, StepFactors{begin, end, {}});
  }
  const TimeLine::Integrals now = line_.integrals_to(double(line_.tick()));
  for (StepFactors& s : steps) {
    const TimeLine::Integrals& mid = line_.integrals_to(0.5 * double(s.begin + s.end));
    s.kicks = {now.gravity - mid.gravity, now.hydro - mid.hydro, now.hydro - line_.integrals_to(double(s.begin)).hydro};
  }
  return steps;
}

const std::array<double, 3>& Simulation::factors_of(const std::vector<StepFactors>& steps, int64_t begin, int64_t end) {
  return std::lower_bound(steps.begin(), steps.end(), std::pair{begin, end}, StepFactors::before)->kicks;
}

void Simulation::predict_gas() {
  // Gas state at the current tick: a particle between kicks moves on with its last
  // acceleration and du/dt from the middle of its step, and its density and h follow
  // the last velocity divergence (as in GADGET-2's drift of SPH quantities).
  ParticleStore& p = snap_.particles;
  const size_t ng = p.count(type_gas);
  const double dt_tick = line_.tick_length();
  const int64_t tick = line_.tick();
  if (line_.comoving()) {
    // The same with the comoving factors; the comoving density also follows the expansion,
    // rho_c = a^3 rho: div (physical, Hubble flow included) minus 3 dln a.
    // The factors depend on the step alone, and the steps are few (one or two a bin): each
    // step's are found once, serially (they fill the cache of integrals), and the threads
    // look them up. Factors kept for every particle took 24 bytes a gas particle at the
    // peak of a step's memory.
    const std::vector<StepFactors> factors = step_factors(ng);
    const double t_now = double(tick) * dt_tick;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < ng; ++i) {
      const auto [kg, kh, kh_begin] = factors_of(factors, step_begin(i), step_end_[i]);
      now_.v[i] = p.vel[i] + kg * p.acc[i] + (kh - kg) * hydro_acc_[i];
      now_.u[i] = std::max(0.0, p.internal_energy[i] + kh * p.internal_energy_rate[i]);
      const double div = p.velocity_divergence[i] * kh_begin - 3 * (t_now - double(step_begin(i)) * dt_tick);
      now_.rho[i] = p.density[i] * std::exp(-div);
      now_.h[i] = p.smoothing_length[i] * std::exp(div / 3);
    }
    return;
  }
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < ng; ++i) {
    const int64_t begin = step_begin(i);
    const double since_mid = (double(tick) - 0.5 * double(begin + step_end_[i])) * dt_tick;
    const double since_begin = double(tick - begin) * dt_tick;
    now_.v[i] = p.vel[i] + since_mid * p.acc[i];
    now_.u[i] = std::max(0.0, p.internal_energy[i] + since_mid * p.internal_energy_rate[i]);
    const double div = p.velocity_divergence[i] * since_begin;
    now_.rho[i] = p.density[i] * std::exp(-div);
    now_.h[i] = p.smoothing_length[i] * std::exp(div / 3);
  }
}

void Simulation::compute_forces(const std::vector<uint32_t>& which, bool use_old_acc) {
  ParticleStore& p = snap_.particles;
  frame_ = line_.frame();
  std::vector<uint32_t>().swap(active_gas_);  // the limiter's list of the last computation; this one's replaces it
  {
    ScopedTimer t(timers_.tree);
    if (processes_.size() > 1) {
      // Each process's tree in the domains' cube: the cells of the one tree, each within
      // one domain (send_crossers_to_owners keeps every particle inside it).
      const KeyCube& cube = domain_.cube();
      tree_.set_root_cube(cube.centre, cube.side);
    }
    gravity_.build_tree(tree_, p, frame_);
  }
  std::vector<uint32_t> gas;
  if (has_gas_) {
    // Gas comes first in the store and `which` is ascending, so the gas is a prefix of it.
    gas.assign(which.begin(), std::partition_point(which.begin(), which.end(),
                                                   [&](uint32_t i) { return p.type[i] == type_gas; }));
    ScopedTimer t(timers_.density);
    predict_gas();
    const HydroStats hs =
        processes_.size() > 1 ? density_on_processes(gas) : sph_density(p, tree_, gas, hydro_, frame_, now_);
    if (hs.not_converged > 0)
      log::warn(log::format("t = %g: smoothing-length iteration did not converge for %llu particles", time(),
                            static_cast<unsigned long long>(hs.not_converged)));
  }
  {
    ScopedTimer t(timers_.walk);
    if (gravity_.params().enabled) {
      const GravityStats s = gravity_.compute(p, tree_, which, use_old_acc, processes_);
      interactions_ += s.node_interactions + s.particle_interactions;
      bytes_sent_ += s.bytes_sent;
      imported_particles_ += s.imported_particles;
      exchange_cpu_seconds_ += s.exchange_cpu_seconds;
      if (processes_.size() > 1) {
        work_.resize(p.size(), 0);
        for (uint32_t i : which) work_[i] += gravity_.cost()[i];
      }
      if (frame_.comoving && gravity_.periodic_box() == 0) {
        // Vacuum boundaries: the particles' comoving force plus (4 pi G / 3) rho_mean x, which
        // takes out the pull of the uniform background the isolated region stands in. x is
        // taken from the centre of mass, where the region's own Hubble flow is centred, so
        // the term sums to zero and momentum is conserved (docs/physics.md#comoving-runs).
        const Background& bg = line_.background();
        const double c = 0.5 * bg.cosmology().omega0 * bg.H0() * bg.H0();
        const Vec3 centre = centre_of_mass();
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
    if (processes_.size() > 1)
      forces_on_processes(gas);
    else
      sph_forces(p, tree_, gas, hydro_, frame_, now_, equation_of_state(now_, p, hydro_), nullptr,
                 frame_.comoving ? &hydro_acc_ : nullptr);
    active_gas_ = std::move(gas);
  }
}

int Simulation::wanted_bin(uint32_t i) const {
  if (!ts_.individual_steps) return 0;
  const ParticleStore& p = snap_.particles;
  // Physical criteria; comoving runs then step in ln a (dln a = H dt), with the frame of
  // this force computation: r'' = (g/a + a_hydro) / a where g = acc - a_hydro. Static
  // runs have a = 1 and step in time.
  const double a = frame_.a;
  const double eps = a * frame_.softening[p.softening_class[i]];
  Vec3 acc = p.acc[i] / (a * a);
  if (frame_.comoving && p.type[i] == type_gas) acc += hydro_acc_[i] * (1 / a - 1 / (a * a));
  // Without gravity there is no softening scale: gas steps follow the Courant condition alone.
  double dt = gravity_.params().enabled ? acceleration_timestep(ts_.eta, eps, acc.norm()) : HUGE_VAL;
  if (p.type[i] == type_gas) {
    dt = std::min(dt, a * sph_courant_timestep(p, i, hydro_));
    if (cooling_.timestep_factor() > 0)
      dt = std::min(dt, cooling_.timestep_factor() *
                            cooling_.cooling_time(p.internal_energy[i], p.density[i] / (a * a * a), frame_));
  }
  return bin_for_step(frame_.comoving ? dt * frame_.hubble : dt, line_.position().dt_top);
}

void Simulation::choose_bins(const std::vector<uint32_t>& which) {
  ParticleStore& p = snap_.particles;
  for (uint32_t i : which) p.time_bin[i] = static_cast<int8_t>(wanted_bin(i));
  if (has_gas_ && ts_.individual_steps) limit_timesteps();
}

void Simulation::open_steps(const std::vector<uint32_t>& which) {
  ParticleStore& p = snap_.particles;
  const int64_t tick = line_.tick();
  for (uint32_t i : which) {
    const int bin = aligned_bin(p.time_bin[i], tick);
    p.time_bin[i] = static_cast<int8_t>(bin);
    set_step(i, tick, tick + bin_ticks(bin));
  }
  kick_all(which, [&](uint32_t i) { return std::pair{double(tick), double(tick) + 0.5 * double(bin_ticks(p.time_bin[i]))}; });
}

double Simulation::apply_kick(uint32_t i, const KickFactors& f) {
  ParticleStore& p = snap_.particles;
  p.vel[i] += f.gravity * p.acc[i];
  if (p.type[i] != type_gas) return 0;
  // Comoving: the hydrodynamic part is kicked with int dt, not int dt/a.
  if (line_.comoving()) p.vel[i] += (f.hydro - f.gravity) * hydro_acc_[i];
  return kick_internal_energy(i, f.hydro);
}

void Simulation::kick(uint32_t i, double tick0, double tick1) {
  note_radiated(apply_kick(i, line_.kick_factors(tick0, tick1)));
}

template <class Ticks>
void Simulation::kick_all(const std::vector<uint32_t>& which, Ticks&& ticks) {
  // A block at a time, so that the factors of every particle are never held at once: the
  // factors first, serially (they fill the cache of integrals), then the kicks in parallel;
  // the radiated energy is summed in list order, whatever the thread count.
  constexpr size_t kBlock = 65536;
  std::vector<KickFactors> factors;
  std::vector<double> radiated;
  for (size_t first = 0; first < which.size(); first += kBlock) {
    const size_t count = std::min(kBlock, which.size() - first);
    factors.resize(count);
    radiated.resize(count);
    for (size_t k = 0; k < count; ++k) {
      const auto [t0, t1] = ticks(which[first + k]);
      factors[k] = line_.kick_factors(t0, t1);
    }
    {
      ScopedTimer t(timers_.kicks);
#pragma omp parallel for schedule(static)
      for (size_t k = 0; k < count; ++k) radiated[k] = apply_kick(which[first + k], factors[k]);
    }
    for (double r : radiated) note_radiated(r);
  }
}

double Simulation::kick_internal_energy(uint32_t i, double dt) {
  ParticleStore& p = snap_.particles;
  if (cooling_.enabled() && dt > 0) {
    // Radiative losses over the half step, exactly, with du/dt from hydrodynamics held fixed.
    const double adiabatic = p.internal_energy[i] + dt * p.internal_energy_rate[i];
    const double a = frame_.a;  // cooling sees the physical density (a = 1 when static)
    p.internal_energy[i] =
        cooling_.kick(p.internal_energy[i], p.density[i] / (a * a * a), dt, p.internal_energy_rate[i], frame_);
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
  {
    ScopedTimer t(timers_.merging);
    const std::vector<MergeRecord> records =
        processes_.size() > 1 ? merge_on_processes(drop)
                              : merge_gas(p, tree_, merging_, frame_, st_.gas_reference_mass,
                                          [&](double u) { return cooling_.temperature(u); }, drop);
    const uint64_t merged = processes_.sum(uint64_t(records.size()));  // on several processes rank 0 has the records
    if (merged == 0) return false;
    outputs_.merges(time(), records);
    st_.merges += merged;
    // Compaction, in this one place: the store, the per-particle step ticks, the gas's
    // hydrodynamic acceleration of comoving runs (and on several processes each particle's
    // place in the whole store and its work).
    const bool several = processes_.size() > 1;
    size_t w = 0;
    for (size_t i = 0; i < drop.size(); ++i)
      if (!drop[i]) {
        step_span_[w] = step_span_[i];
        step_end_[w] = step_end_[i];
        if (i < hydro_acc_.size()) hydro_acc_[w] = hydro_acc_[i];  // gas first, so w <= i there
        if (several) {
          origin_[w] = origin_[i];
          work_[w] = work_[i];
        }
        ++w;
      }
    step_span_.resize(w);
    step_end_.resize(w);
    if (several) {
      origin_.resize(w);
      work_.resize(w);
    }
    p.remove_marked(drop);
    now_.resize(p.count(type_gas));
    if (!hydro_acc_.empty()) hydro_acc_.resize(p.count(type_gas));
    has_gas_ = processes_.any(p.count(type_gas) > 0);
  }
  // Every particle is synchronised here: recompute densities (the neighbours of merged
  // particles change) and forces for the new configuration before the opening kicks.
  active.resize(p.size());
  std::iota(active.begin(), active.end(), 0u);
  compute_forces(active, true);
  return true;
}

void Simulation::limit_timesteps() {
  // Sleeping neighbours woken by the limiter: their opening kick is corrected to the shorter
  // step (a negative kick takes back the part beyond the new mid-step).
  ParticleStore& p = snap_.particles;
  const std::vector<Wakeup> woken =
      processes_.size() > 1 ? limit_timesteps_on_processes()
                            : limit_neighbour_steps(
                                  p.time_bin,
                                  [&](const PairListVisitor& visit) {
                                    for_each_pair_list(p, tree_, active_gas_, now_.h, visit);
                                  },
                                  step_end_, line_.tick(), hydro_.max_level_difference, p.count(type_gas));
  for (const Wakeup& w : woken) {
    const int64_t begin = step_begin(w.particle);
    kick(w.particle, 0.5 * double(begin + step_end_[w.particle]), 0.5 * double(begin + w.step_end));
    set_step(w.particle, begin, w.step_end);
    p.time_bin[w.particle] = w.bin;
  }
  woken_ += processes_.sum(uint64_t(woken.size()));  // of all processes
}

void Simulation::correct_long_range_kicks(int64_t sync_tick) {
  // TreePM holds the mesh's force between synchronisation points. A particle on shorter
  // steps than the top step therefore took the held force a_0 over [t_0, m] and the new
  // one a_1 only in its closing half-kick over [m, t_1] (m: the middle of its last step).
  // GADGET's split kicks a_0 over the first half of the top step and a_1 over the second;
  // this kick makes up the difference, (a_1 - a_0) over [t_mid, m], so that the long-range
  // impulse is second order whatever the particle's step.
  const std::vector<Vec3>& change = gravity_.long_range_change();
  ParticleStore& p = snap_.particles;
  if (change.size() != p.size()) {
    gravity_.release_long_range_change();
    return;
  }
  ScopedTimer t(timers_.integrate);
  const double t_mid = double(sync_tick) - 0.5 * double(bin_ticks(0));
  for (size_t i = 0; i < p.size(); ++i) {
    const double m = 0.5 * double(step_begin(i) + step_end_[i]);
    if (m > t_mid) p.vel[i] += line_.kick_factors(t_mid, m).gravity * change[i];
  }
  gravity_.release_long_range_change();
}

bool Simulation::do_step() {
  ParticleStore& p = snap_.particles;
  const size_t n = p.size();
  // The next step to end, on any process.
  const int64_t next = processes_.min(step_end_.empty() ? INT64_MAX : *std::min_element(step_end_.begin(), step_end_.end()));
  const double dt_step = double(next - line_.tick()) * line_.tick_length();
  const double dt_drift = line_.drift_factor(line_.tick(), next);
  std::vector<uint32_t> active;
  {
    ScopedTimer t(timers_.integrate);
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; ++i) p.pos[i] += dt_drift * p.vel[i];
    if (const double box = gravity_.periodic_box(); box > 0) {
#pragma omp parallel for schedule(static)
      for (size_t i = 0; i < n; ++i)
        for (int d = 0; d < 3; ++d) p.pos[i][d] = into_box(p.pos[i][d], box);
    }
    line_.advance_to(next);
  }
  send_crossers_to_owners();
  active.reserve(size_t(std::count(step_end_.begin(), step_end_.end(), next)));
  for (size_t i = 0; i < p.size(); ++i)
    if (step_end_[i] == next) active.push_back(static_cast<uint32_t>(i));
  const uint64_t before = interactions_;
  last_active_ = active.size();
  compute_forces(active, true);
  check_numerics(active);
  ++st_.step;
  correct_long_range_kicks(next);
  {
    ScopedTimer t(timers_.integrate);
    kick_all(active, [&](uint32_t i) { return std::pair{0.5 * double(step_begin(i) + step_end_[i]), double(step_end_[i])}; });
  }
  if (processes_.size() == 1)
    outputs_.step(st_.step, time(), dt_step, active.size(), interactions_ - before, wall_seconds());
  else
    outputs_.step(st_.step, time(), dt_step, size_t(processes_.sum(uint64_t(active.size()))),
                  processes_.sum(interactions_ - before), wall_seconds());
  if (line_.tick() % bin_ticks(0) == 0) {  // a full synchronisation point
    const bool segment_end = line_.segment_done();
    write_statistics(segment_end);
    if (segment_end) {
      write_output();
      if (!line_.next_segment(ts_.max_step)) return false;
    }
    // Every particle's state is now that of this tick, as of a step that begins here: so
    // predict_gas takes it as it is when merging recomputes the forces.
    empty_steps(p.size(), line_.tick());
    if (merging_.enabled && has_gas_) merge_step(active);
  }
  {
    ScopedTimer t(timers_.integrate);
    choose_bins(active);
  }
  if (processes_.size() > 1 && line_.tick() % bin_ticks(0) == 0) {
    // Every particle is synchronised here and has its next bin (the limiter read the force
    // loop's neighbour lists, which name particles where they are now); they move with it.
    rebalance_if_needed();
    active.resize(snap_.particles.size());
    std::iota(active.begin(), active.end(), 0u);
  }
  {
    ScopedTimer t(timers_.integrate);
    open_steps(active);
  }
  progress_line();
  return true;
}

void Simulation::note_radiated(double e) {
  if (processes_.size() > 1)
    radiated_here_ += e;
  else
    st_.radiated += e;
}

void Simulation::sum_radiated() {
  if (processes_.size() == 1) return;
  st_.radiated = processes_.in_rank_order(st_.radiated, [&](double sum) { return sum + radiated_here_; });
  radiated_here_ = 0;
}

void Simulation::write_statistics(bool force) {
  sum_radiated();
  const double t = time();
  const double tol = 1e-12 * std::max(1.0, std::fabs(t));
  const bool due = force || stat_interval_ <= 0 || t >= st_.next_stat_time - tol;
  // Comoving runs integrate the Layzer-Irvine term at every full synchronisation point.
  if (!due && !line_.comoving()) return;
  ScopedTimer timer(timers_.stats);
  const ParticleStore& p = snap_.particles;
  GlobalStats s = compute_global_stats(p, processes_);
  s.radiated = st_.radiated;
  if (line_.comoving())
    st_.layzer_irvine.update(s, p, processes_, t, scale_factor(), line_.background(), hydro_.gamma,
                             gravity_.periodic_box() == 0);
  if (!due) return;
  std::vector<double> used(kMaxBin + 1, 0);
  for (auto b : p.time_bin) used[std::max<int>(0, b)] = 1;
  processes_.max(used);
  int hi = 0;
  for (int b = 0; b <= kMaxBin; ++b)
    if (used[b] > 0) {
      s.levels++;
      hi = b;
    }
  s.dt_min = std::ldexp(line_.position().dt_top, -hi);
  outputs_.statistics(t, s, wall_seconds());
  // Every process has the same sums, so every one stops or goes on alike.
  guard_stop_ = st_.guard.check(s, t, line_.comoving());
  if (stat_interval_ > 0)
    while (st_.next_stat_time <= t + tol) st_.next_stat_time += stat_interval_;
}

void Simulation::write_state(const std::string& path, const SnapshotSet* set) {
  if (line_.comoving()) {
    const double a = scale_factor();
    snap_.header.time = a;
    snap_.header.redshift = 1 / a - 1;
    snap_.header.comoving = true;
  } else {
    snap_.header.time = time();
  }
  // The file gets GADGET's velocity variable; the run keeps w.
  write_snapshot(path, snap_, &params_, true, set, set ? nullptr : &processes_, line_.file_velocity_divisor());
}

void Simulation::write_output() {
  ScopedTimer t(timers_.io);
  const double started = now_seconds();
  const std::string base = log::format("%s/%s_%04d", out_dir_.c_str(), basename_.c_str(), st_.next_snapshot);
  if (processes_.size() > 1 && file_per_process_) {
    // Each process its own particles, in the order of the whole store: one piece of a
    // GADGET multi-file set, which our readers and yt take whole.
    SnapshotSet set;
    set.files = processes_.size();
    const auto mine = snap_.particles.counts();
    std::vector<uint64_t> total(mine.begin(), mine.end());
    processes_.sum(total);
    std::copy(total.begin(), total.end(), set.total.begin());
    write_state(log::format("%s.%d.hdf5", base.c_str(), processes_.rank()), &set);
    log::info(line_.when(time()) + log::format(": wrote %s.0.hdf5 to %s.%d.hdf5", base.c_str(), base.c_str(),
                                               processes_.size() - 1));
  } else {
    write_state(base + ".hdf5");
    log::info(line_.when(time()) + ": wrote " + base + ".hdf5");
  }
  longest_write_ = std::max(longest_write_, now_seconds() - started);
  ++st_.next_snapshot;
}

void Simulation::progress_line() {
  const double t = time();
  const size_t active = size_t(processes_.sum(uint64_t(last_active_)));
  outputs_.progress().update(now_seconds(), wall_seconds(), line_.span(t), line_.fraction_done(t),
                             log::format("step %llu, active %zu / %zu", static_cast<unsigned long long>(st_.step),
                                         active, total_particles()),
                             false);
}

void Simulation::check_numerics(const std::vector<uint32_t>& which) {
  const ParticleStore& p = snap_.particles;
  const double dt_min = ts_.min_step;
  for (uint32_t i : which) {
    const char* field = nullptr;
    if (!p.pos[i].allFinite()) field = "position";
    else if (!p.vel[i].allFinite()) field = "velocity";
    else if (!p.acc[i].allFinite()) field = "acceleration";
    else if (p.type[i] == type_gas && !(std::isfinite(p.internal_energy[i]) && p.internal_energy[i] >= 0))
      field = "internal energy (negative or not finite)";
    else if (p.type[i] == type_gas && !(std::isfinite(p.density[i]) && p.density[i] > 0))
      field = "density (not positive or not finite)";
    else if (p.type[i] == type_gas && !(std::isfinite(p.smoothing_length[i]) && p.smoothing_length[i] > 0))
      field = "smoothing length";
    else if (dt_min > 0 && std::ldexp(line_.position().dt_top, -wanted_bin(i)) < dt_min)
      field = "time step (below TimeIntegration:min_step)";
    if (!field) continue;
    fault_ = log::format("%s: particle ID %llu (type %d) has a bad %s", line_.when(time()).c_str(),
                         static_cast<unsigned long long>(p.id[i]), int(p.type[i]), field);
    return;
  }
}

int Simulation::stop_on_fault() {
  const std::string path = out_dir_ + "/crash.hdf5";
  write_state(path);
  if (!fault_.empty()) log::error(fault_ + "; the state is in " + path + " (Potential and Acceleration included)");
  outputs_.timing(timers_, wall_seconds(), cpu_seconds(), counts());
  return 5;
}

RunCounts Simulation::counts() const {
  auto mean_seconds = [&](double s) { return 1e-9 * double(processes_.sum(uint64_t(1e9 * s))) / processes_.size(); };
  const double communication = mean_seconds(processes_.communication_seconds());
  const GasHalo::Counts& halo = halo_.counts();
  const uint64_t sph_bytes = processes_.sum(halo.bytes_sent);
  return {st_.step,
          woken_,
          st_.merges,
          processes_.sum(interactions_),
          processes_.size(),
          processes_.sum(bytes_sent_) + sph_bytes,
          rebalances_,
          communication,
          processes_.sum(imported_particles_),
          mean_seconds(exchange_cpu_seconds_),
          crossers_sent_,
          merge_rounds_,
          sph_bytes,
          processes_.sum(halo.ghosts_received),
          mean_seconds(halo.exchange_cpu_seconds)};
}

int Simulation::run() {
  double longest_step = 0;
  while (true) {
    const double step_start = now_seconds();
    const bool more = do_step();
    longest_step = std::max(longest_step, now_seconds() - step_start);
    if (processes_.any(!fault_.empty())) return stop_on_fault();
    if (!guard_stop_.empty()) {
      if (processes_.is_root()) log::error(guard_stop_ + "; stopping");  // every process judged alike
      outputs_.timing(timers_, wall_seconds(), cpu_seconds(), counts());
      return 4;
    }
    if (!more) break;
    // Several processes decide together: any one signalled, rank 0's file and clock.
    const bool signalled = processes_.any(g_stop_signal.load() != 0);
    // GADGET's stop file: a file STOP in the output folder checkpoints and stops the run.
    std::error_code ec;
    const bool stop_file = processes_.any(processes_.is_root() && std::filesystem::remove(out_dir_ + "/STOP", ec));
    const bool stop_now = stop_file || (stop_after_steps_ > 0 && st_.step >= uint64_t(stop_after_steps_));
    const bool periodic = processes_.any(processes_.is_root() && checkpoint_interval_ > 0 &&
                                         now_seconds() - last_checkpoint_wall_ > checkpoint_interval_);
    const bool requested = processes_.any(g_checkpoint_signal.exchange(0) != 0);
    // A job's time limit: the next step and a checkpoint after it must still fit, with room
    // for steps and writes longer than any so far.
    const bool out_of_time =
        processes_.any(processes_.is_root() && wall_limit_ > 0 &&
                       now_seconds() - wall_start_ + 2 * longest_step + 2 * longest_write_ > wall_limit_);
    if (signalled || stop_now || periodic || requested || out_of_time) {
      write_checkpoint();
      last_checkpoint_wall_ = now_seconds();
      if (signalled || stop_now || out_of_time) {
        const std::string why = signalled     ? " (signal)"
                                : stop_file   ? " (STOP file)"
                                : out_of_time ? log::format(" (Restart:wall_limit_s = %g s)", wall_limit_)
                                              : std::string();
        log::info(log::format("stopped at t = %.6g after step %llu%s; resume with --restart", time(),
                              static_cast<unsigned long long>(st_.step), why.c_str()));
        outputs_.timing(timers_, wall_seconds(), cpu_seconds(), counts());
        return 3;
      }
    }
  }
  outputs_.timing(timers_, wall_seconds(), cpu_seconds(), counts());
  outputs_.progress().finish(log::format("done at %s: %llu steps, wall %.1f s, cpu %.1f s", line_.when(time()).c_str(),
                                         static_cast<unsigned long long>(st_.step), wall_seconds(), cpu_seconds()));
  return 0;
}

}  // namespace protogal
