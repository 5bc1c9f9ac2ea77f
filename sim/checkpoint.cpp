// Checkpoints: the whole integrator state in one HDF5 file, so that a resumed run takes
// exactly the same steps as an uninterrupted one (same thread count) and ends bit-identical.
#include <cmath>
#include <filesystem>

#include "atomic_file.hpp"
#include "error.hpp"
#include "hdf5_util.hpp"
#include "log.hpp"
#include "simulation.hpp"

namespace protogal {

namespace {

constexpr int32_t kCheckpointVersion = 3;

std::vector<double> flatten(const std::vector<Vec3>& v) {
  std::vector<double> out(3 * v.size());
  for (size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) out[3 * i + k] = v[i][k];
  return out;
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
  const double t0 = wall_seconds();
  const std::string path = checkpoint_path();
  ensure_parent_directory(path);
  AtomicPath out(path);
  {
    h5::Handle f = h5::create_file(out.temp());
    h5::Handle s = h5::create_group(f.get(), "State");
    h5::write_attr(s.get(), "CheckpointVersion", kCheckpointVersion);
    h5::write_attr(s.get(), "segment", int64_t(st_.segment));
    h5::write_attr(s.get(), "tick", int64_t(st_.tick));
    h5::write_attr(s.get(), "top_steps", int64_t(st_.top_steps));
    h5::write_attr(s.get(), "dt_top", st_.dt_top);
    h5::write_attr(s.get(), "step", int64_t(st_.step));
    h5::write_attr(s.get(), "next_snapshot", int64_t(st_.next_snapshot));
    h5::write_attr(s.get(), "next_stat_time", st_.next_stat_time);
    h5::write_attr(s.get(), "energy_bytes", int64_t(st_.energy_bytes));
    h5::write_attr(s.get(), "timesteps_bytes", int64_t(st_.timesteps_bytes));
    h5::write_attr(s.get(), "wall_seconds", wall_seconds());
    h5::write_attr(s.get(), "cpu_seconds", cpu_seconds());
    h5::write_attr(s.get(), "radiated", st_.radiated);
    h5::write_attr(s.get(), "units", std::vector<double>{units_.length_cm, units_.mass_g, units_.velocity_cm_per_s, units_.G});
    h5::write_attr(s.get(), "gas_reference_mass", st_.gas_reference_mass);
    h5::write_attr(s.get(), "merges_bytes", int64_t(st_.merges_bytes));
    h5::write_attr(s.get(), "merges", int64_t(st_.merges));
    h5::write_attr(s.get(), "sync_times", sync_times_);
    h5::write_attr(s.get(), "parameters", params_.to_yaml());
    h5::write_attr(s.get(), "box_size", snap_.header.box_size);
    h5::write_attr(s.get(), "comoving", int32_t(comoving_ ? 1 : 0));
    if (comoving_) {
      const Cosmology& c = background_->cosmology();
      h5::write_attr(s.get(), "cosmology", std::vector<double>{c.omega0, c.omega_lambda, c.omega_baryon, c.hubble_param});
      h5::write_attr(s.get(), "layzer_irvine",
                     std::vector<double>{st_.li_integral, st_.li_last_integrand, st_.li_last_time, st_.li_started ? 1.0 : 0.0});
    }

    const ParticleStore& p = snap_.particles;
    h5::Handle g = h5::create_group(f.get(), "Particles");
    const size_t n = p.size(), ng = p.count(type_gas);
    h5::write_dataset(g.get(), "type", widen(p.type).data(), n);
    h5::write_dataset(g.get(), "id", p.id.data(), n);
    h5::write_dataset(g.get(), "mass", p.mass.data(), n, 1);
    h5::write_dataset(g.get(), "pos", flatten(p.pos).data(), n, 3);
    h5::write_dataset(g.get(), "vel", flatten(p.vel).data(), n, 3);
    h5::write_dataset(g.get(), "acc", flatten(p.acc).data(), n, 3);
    h5::write_dataset(g.get(), "pot", p.pot.data(), n, 1);
    h5::write_dataset(g.get(), "softening_class", widen(p.softening_class).data(), n);
    h5::write_dataset(g.get(), "time_bin", widen(p.time_bin).data(), n);
    const std::vector<std::vector<double>*> gas = const_cast<ParticleStore&>(p).gas_arrays();
    for (size_t k = 0; k < gas.size(); ++k)
      h5::write_dataset(g.get(), "gas" + std::to_string(k), gas[k]->data(), ng, 1);
    std::vector<uint64_t> b(step_begin_.begin(), step_begin_.end()), e(step_end_.begin(), step_end_.end());
    h5::write_dataset(g.get(), "step_begin", b.data(), n);
    h5::write_dataset(g.get(), "step_end", e.data(), n);
    h5::write_attr(s.get(), "woken", int64_t(woken_));
    if (comoving_) h5::write_dataset(g.get(), "hydro_acc", flatten(hydro_acc_).data(), ng, 3);
  }
  // Keep the previous checkpoint until the new one is complete.
  std::error_code ec;
  if (std::filesystem::exists(path)) std::filesystem::rename(path, path + ".bak", ec);
  out.commit();
  timers_.io += wall_seconds() - t0;
  log::info(log::format("t = %.6g: checkpoint %s", time(), path.c_str()));
}

void Simulation::resume() {
  const std::string path = checkpoint_path();
  const std::string w = "'" + path + "'";
  h5::Handle f = h5::open_file(path);
  h5::Handle s = h5::open_group(f.get(), "State", path);
  if (h5::read_attr_int(s.get(), "CheckpointVersion", w) != kCheckpointVersion)
    throw InputError(w + ": checkpoint written by an incompatible protogal version");
  st_.segment = static_cast<int>(h5::read_attr_int(s.get(), "segment", w));
  st_.tick = h5::read_attr_int(s.get(), "tick", w);
  st_.top_steps = h5::read_attr_int(s.get(), "top_steps", w);
  st_.dt_top = h5::read_attr_double(s.get(), "dt_top", w);
  st_.step = static_cast<uint64_t>(h5::read_attr_int(s.get(), "step", w));
  st_.next_snapshot = static_cast<int>(h5::read_attr_int(s.get(), "next_snapshot", w));
  st_.next_stat_time = h5::read_attr_double(s.get(), "next_stat_time", w);
  st_.energy_bytes = static_cast<uint64_t>(h5::read_attr_int(s.get(), "energy_bytes", w));
  st_.timesteps_bytes = static_cast<uint64_t>(h5::read_attr_int(s.get(), "timesteps_bytes", w));
  st_.wall_before = h5::read_attr_double(s.get(), "wall_seconds", w);
  st_.cpu_before = h5::read_attr_double(s.get(), "cpu_seconds", w);
  st_.radiated = h5::read_attr_double(s.get(), "radiated", w);
  snap_.header = SnapshotHeader{};
  comoving_ = h5::read_attr_int(s.get(), "comoving", w) != 0;
  if (comoving_) {
    const auto c = h5::read_attr_doubles(s.get(), "cosmology", w);
    const auto li = h5::read_attr_doubles(s.get(), "layzer_irvine", w);
    if (c.size() != 4 || li.size() != 4) throw InputError(w + ": attributes cosmology and layzer_irvine should hold 4 values");
    snap_.header.cosmology = Cosmology{c[0], c[1], c[2], c[3]};
    snap_.header.has_cosmology = snap_.header.comoving = true;
    st_.li_integral = li[0];
    st_.li_last_integrand = li[1];
    st_.li_last_time = li[2];
    st_.li_started = li[3] != 0;
  }
  {
    const auto u = h5::read_attr_doubles(s.get(), "units", w);
    if (u.size() != 4) throw InputError(w + ": attribute units should hold 4 values");
    UnitSystem us;
    us.length_cm = u[0];
    us.mass_g = u[1];
    us.velocity_cm_per_s = u[2];
    us.G = u[3];
    units_ = us;
    if (comoving_) {
      background_.emplace(snap_.header.cosmology, hubble_100_internal(units_));
      softening_comoving_ = GravityParams::from(params_, units_.G).softening;
    }
    adopt_units(us);
  }
  st_.gas_reference_mass = h5::read_attr_double(s.get(), "gas_reference_mass", w);
  st_.merges_bytes = static_cast<uint64_t>(h5::read_attr_int(s.get(), "merges_bytes", w));
  st_.merges = static_cast<uint64_t>(h5::read_attr_int(s.get(), "merges", w));
  sync_times_ = h5::read_attr_doubles(s.get(), "sync_times", w);
  snap_.header.box_size = h5::read_attr_double(s.get(), "box_size", w);
  const double end_param = params_.real("TimeIntegration", "time_end");
  if (std::fabs(sync_times_.back() - (comoving_ ? std::log(std::max(end_param, 1e-300)) : end_param)) >
      1e-12 * std::max(1.0, std::fabs(sync_times_.back())))
    log::warn(log::format("the checkpoint runs to t = %g; TimeIntegration:time_end from the parameters is ignored",
                          sync_times_.back()));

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
  woken_ = static_cast<uint64_t>(h5::read_attr_int(s.get(), "woken", w));
  p.check_consistent();
  snap_.header.units = units_;
  setup_hydro();
  if (comoving_) hydro_acc_ = unflatten(h5::read_doubles(g.get(), "hydro_acc", ng, 3, w));

  energy_.open(out_dir_ + "/energy.csv", units_, st_.energy_bytes, true);
  const std::string ts = out_dir_ + "/timesteps.csv";
  std::error_code ec;
  std::filesystem::resize_file(ts, st_.timesteps_bytes, ec);
  if (ec) throw InputError("cannot truncate '" + ts + "' to its length at the checkpoint: " + ec.message());
  timesteps_.open(ts, std::ios::app);
  if (merging_.enabled) {
    const std::string mf = out_dir_ + "/merges.csv";
    std::filesystem::resize_file(mf, st_.merges_bytes, ec);
    if (ec) throw InputError("cannot truncate '" + mf + "' to its length at the checkpoint: " + ec.message());
    merges_.open(mf, std::ios::app);
  }
  progress_.start(log::format("resumed from %s at %s, step %llu", path.c_str(), time_line(time()).c_str(),
                              static_cast<unsigned long long>(st_.step)));
}

}  // namespace protogal
