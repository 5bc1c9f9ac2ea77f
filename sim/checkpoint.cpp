// Checkpoints: the whole integrator state in one HDF5 file, so that a resumed run takes
// exactly the same steps as an uninterrupted one (same thread count) and ends bit-identical.
// The scalar state is described once, in checkpoint_fields, for writing and reading.
#include <cmath>
#include <filesystem>
#include <type_traits>

#include "atomic_file.hpp"
#include "error.hpp"
#include "hdf5_util.hpp"
#include "log.hpp"
#include "simulation.hpp"

namespace protogal {

namespace {

constexpr int32_t kCheckpointVersion = 5;

/// Every scalar of the checkpointed state, by attribute name: `f(name, field)` for each.
template <class F>
void checkpoint_fields(TimeLine::Position& pos, RunState& st, RunOutputs::Lengths& lengths, uint64_t& woken, F&& f) {
  f("segment", pos.segment);
  f("tick", pos.tick);
  f("top_steps", pos.top_steps);
  f("dt_top", pos.dt_top);
  f("step", st.step);
  f("next_snapshot", st.next_snapshot);
  f("next_stat_time", st.next_stat_time);
  f("wall_seconds", st.wall_before);
  f("cpu_seconds", st.cpu_before);
  f("radiated", st.radiated);
  f("gas_reference_mass", st.gas_reference_mass);
  f("merges", st.merges);
  f("woken", woken);
  f("energy_bytes", lengths.energy);
  f("timesteps_bytes", lengths.timesteps);
  f("merges_bytes", lengths.merges);
  f("layzer_irvine_integral", st.layzer_irvine.integral);
  f("layzer_irvine_last_integrand", st.layzer_irvine.last_integrand);
  f("layzer_irvine_last_time", st.layzer_irvine.last_time);
  f("layzer_irvine_started", st.layzer_irvine.started);
  f("guard_reference_energy", st.guard.reference_energy);
  f("guard_energy_scale", st.guard.energy_scale);
  f("guard_reference_momentum_x", st.guard.reference_momentum[0]);
  f("guard_reference_momentum_y", st.guard.reference_momentum[1]);
  f("guard_reference_momentum_z", st.guard.reference_momentum[2]);
  f("guard_started", st.guard.started);
  f("guard_warned_energy", st.guard.warned_energy);
  f("guard_warned_momentum", st.guard.warned_momentum);
}

std::vector<Vec3> unflatten(const std::vector<double>& d) {
  std::vector<Vec3> v(d.size() / 3);
  for (size_t i = 0; i < v.size(); ++i) v[i] = Vec3(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
  return v;
}

template <class T>
std::vector<int32_t> widen(const std::vector<T>& v) {
  return std::vector<int32_t>(v.begin(), v.end());
}

}  // namespace

std::string Simulation::checkpoint_path() const { return out_dir_ + "/restart/restart.hdf5"; }

void Simulation::write_checkpoint() {
  // The whole state in the order of one process, so that any number of processes resumes it.
  sum_radiated();
  on_whole_state([&] { write_named(checkpoint_path(), [&] { write_checkpoint_file(); }); });
}

void Simulation::write_checkpoint_file() {
  const double t0 = wall_seconds();
  const std::string path = checkpoint_path();
  ensure_parent_directory(path);
  AtomicPath out(path);
  {
    h5::Handle f = h5::create_file(out.temp());
    h5::Handle s = h5::create_group(f.get(), "State");
    h5::write_attr(s.get(), "CheckpointVersion", kCheckpointVersion);
    TimeLine::Position pos = line_.position();
    RunState st = st_;
    st.wall_before = wall_seconds();
    st.cpu_before = cpu_seconds();
    RunOutputs::Lengths lengths = outputs_.lengths();
    uint64_t woken = woken_;
    checkpoint_fields(pos, st, lengths, woken, [&](const char* name, auto& v) {
      if constexpr (std::is_floating_point_v<std::decay_t<decltype(v)>>) h5::write_attr(s.get(), name, double(v));
      else h5::write_attr(s.get(), name, int64_t(v));
    });
    h5::write_attr(s.get(), "units", std::vector<double>{units_.length_cm, units_.mass_g, units_.velocity_cm_per_s, units_.G});
    h5::write_attr(s.get(), "sync_times", line_.sync_times());
    h5::write_attr(s.get(), "parameters", params_.to_yaml());
    h5::write_attr(s.get(), "box_size", snap_.header.box_size);
    h5::write_attr(s.get(), "comoving", int32_t(line_.comoving() ? 1 : 0));
    if (line_.comoving()) {
      const Cosmology& c = line_.background().cosmology();
      h5::write_attr(s.get(), "cosmology", std::vector<double>{c.omega0, c.omega_lambda, c.omega_baryon, c.hubble_param});
    }

    const ParticleStore& p = snap_.particles;
    h5::Handle g = h5::create_group(f.get(), "Particles");
    const size_t n = p.size(), ng = p.count(type_gas);
    h5::write_dataset(g.get(), "type", widen(p.type).data(), n);
    h5::write_dataset(g.get(), "id", p.id.data(), n);
    h5::write_dataset(g.get(), "mass", p.mass.data(), n, 1);
    h5::write_dataset(g.get(), "pos", packed_doubles(p.pos), n, 3);
    h5::write_dataset(g.get(), "vel", packed_doubles(p.vel), n, 3);
    h5::write_dataset(g.get(), "acc", packed_doubles(p.acc), n, 3);
    h5::write_dataset(g.get(), "pot", p.pot.data(), n, 1);
    h5::write_dataset(g.get(), "softening_class", widen(p.softening_class).data(), n);
    h5::write_dataset(g.get(), "time_bin", widen(p.time_bin).data(), n);
    const std::vector<std::vector<double>*> gas = const_cast<ParticleStore&>(p).gas_arrays();
    for (size_t k = 0; k < gas.size(); ++k)
      h5::write_dataset(g.get(), "gas" + std::to_string(k), gas[k]->data(), ng, 1);
    std::vector<uint64_t> b(step_begin_.begin(), step_begin_.end()), e(step_end_.begin(), step_end_.end());
    h5::write_dataset(g.get(), "step_begin", b.data(), n);
    h5::write_dataset(g.get(), "step_end", e.data(), n);
    if (line_.comoving()) h5::write_dataset(g.get(), "hydro_acc", packed_doubles(hydro_acc_), ng, 3);
    if (!whole_owner_.empty()) {  // several processes: who held each particle
      h5::write_dataset(g.get(), "process", whole_owner_.data(), n);
      h5::write_dataset(g.get(), "work", whole_work_.data(), n);
      h5::write_attr(g.get(), "processes", int32_t(processes_.size()));
    }
    if (gravity_.periodic_box() > 0) {
      h5::write_dataset(g.get(), "pm_acc", packed_doubles(gravity_.long_range_acc()), n, 3);
      h5::write_dataset(g.get(), "pm_pot", gravity_.long_range_pot().data(), n, 1);
    }
    h5::finish_file(f);
  }
  out.commit_keeping_previous(path + ".bak");
  timers_.io += wall_seconds() - t0;
  log::info(log::format("t = %.6g: checkpoint %s", time(), path.c_str()));
}

void Simulation::resume() {
  resume_whole();
  keep_own_domain();
}

void Simulation::resume_whole() {
  const std::string path = checkpoint_path(), backup = path + ".bak";
  try {
    resume_from(path);
  } catch (const InputError& e) {
    if (!std::filesystem::exists(backup)) throw;
    // The damaged file is kept aside for a look, and the previous checkpoint takes its name,
    // so the next one keeps a good file as its backup.
    std::error_code ec;
    std::filesystem::rename(path, path + ".damaged", ec);
    std::filesystem::create_hard_link(backup, path, ec);
    if (ec) std::filesystem::copy_file(backup, path, ec);
    log::warn(std::string(e.what()) + "; resuming from the previous checkpoint (the damaged file is now " + path +
              ".damaged)");
    resume_from(path);
  }
}

void Simulation::resume_from(const std::string& path) {
  const std::string w = "'" + path + "'";
  h5::Handle f = h5::open_file(path);
  h5::Handle s = h5::open_group(f.get(), "State", path);
  if (h5::read_attr_int(s.get(), "CheckpointVersion", w) != kCheckpointVersion)
    throw InputError(w + ": checkpoint written by an incompatible protogal version");
  TimeLine::Position pos;
  RunOutputs::Lengths lengths;
  st_.guard = ConservationGuard::from(params_, !merging_.enabled, processes_.is_root());
  checkpoint_fields(pos, st_, lengths, woken_, [&](const char* name, auto& v) {
    using T = std::decay_t<decltype(v)>;
    if constexpr (std::is_floating_point_v<T>) v = h5::read_attr_double(s.get(), name, w);
    else v = static_cast<T>(h5::read_attr_int(s.get(), name, w));
  });
  snap_.header = SnapshotHeader{};
  const bool comoving = h5::read_attr_int(s.get(), "comoving", w) != 0;
  if (comoving) {
    const auto c = h5::read_attr_doubles(s.get(), "cosmology", w);
    if (c.size() != 4) throw InputError(w + ": attribute cosmology should hold 4 values");
    snap_.header.cosmology = Cosmology{c[0], c[1], c[2], c[3]};
    snap_.header.has_cosmology = snap_.header.comoving = true;
  }
  const auto u = h5::read_attr_doubles(s.get(), "units", w);
  if (u.size() != 4) throw InputError(w + ": attribute units should hold 4 values");
  UnitSystem us;
  us.length_cm = u[0];
  us.mass_g = u[1];
  us.velocity_cm_per_s = u[2];
  us.G = u[3];
  adopt_units(us, comoving ? &snap_.header.cosmology : nullptr);
  line_.restore(h5::read_attr_doubles(s.get(), "sync_times", w), pos);
  snap_.header.box_size = h5::read_attr_double(s.get(), "box_size", w);
  gravity_.set_periodic(snap_.header.box_size);
  const double end_param = params_.real("TimeIntegration", "time_end");
  const double t_last = line_.sync_times().back();
  if (std::fabs(t_last - (comoving ? std::log(std::max(end_param, 1e-300)) : end_param)) >
      1e-12 * std::max(1.0, std::fabs(t_last)))
    log::warn(log::format("the checkpoint runs to t = %g; TimeIntegration:time_end from the parameters is ignored",
                          t_last));

  h5::Handle g = h5::open_group(f.get(), "Particles", path);
  const size_t n = h5::dataset_shape(g.get(), "id", w).rows;
  const auto types = h5::read_i32s(g.get(), "type", n, w);
  size_t ng = 0;
  for (auto t : types) ng += (t == type_gas);
  ParticleStore& p = snap_.particles;
  p.resize(n, ng);
  p.type.assign(types.begin(), types.end());
  p.id = h5::read_u64s(g.get(), "id", n, w);
  p.mass = h5::read_doubles(g.get(), "mass", n, 1, w);
  p.pos = unflatten(h5::read_doubles(g.get(), "pos", n, 3, w));
  p.vel = unflatten(h5::read_doubles(g.get(), "vel", n, 3, w));
  p.acc = unflatten(h5::read_doubles(g.get(), "acc", n, 3, w));
  p.pot = h5::read_doubles(g.get(), "pot", n, 1, w);
  const auto sc = h5::read_i32s(g.get(), "softening_class", n, w);
  p.softening_class.assign(sc.begin(), sc.end());
  const auto tb = h5::read_i32s(g.get(), "time_bin", n, w);
  p.time_bin.assign(tb.begin(), tb.end());
  const std::vector<std::vector<double>*> gas = p.gas_arrays();
  for (size_t k = 0; k < gas.size(); ++k) *gas[k] = h5::read_doubles(g.get(), "gas" + std::to_string(k), ng, 1, w);
  const auto b = h5::read_u64s(g.get(), "step_begin", n, w), e = h5::read_u64s(g.get(), "step_end", n, w);
  step_begin_.assign(b.begin(), b.end());
  step_end_.assign(e.begin(), e.end());
  resumed_owner_.clear();
  resumed_work_.clear();
  resumed_processes_ = 1;
  if (h5::exists(g.get(), "process")) {
    resumed_owner_ = h5::read_i32s(g.get(), "process", n, w);
    resumed_work_ = h5::read_u64s(g.get(), "work", n, w);
    resumed_processes_ = int(h5::read_attr_int(g.get(), "processes", w));
  }
  p.check_consistent();
  snap_.header.units = units_;
  setup_hydro();
  if (comoving) hydro_acc_ = unflatten(h5::read_doubles(g.get(), "hydro_acc", ng, 3, w));
  if (gravity_.periodic_box() > 0)
    gravity_.restore_long_range(unflatten(h5::read_doubles(g.get(), "pm_acc", n, 3, w)),
                                h5::read_doubles(g.get(), "pm_pot", n, 1, w));
  outputs_.resume(units_, merging_.enabled, lengths);
  outputs_.progress().start(log::format("resumed from %s at %s, step %llu", path.c_str(),
                                        line_.span(time()).c_str(), static_cast<unsigned long long>(st_.step)));
}

}  // namespace protogal
