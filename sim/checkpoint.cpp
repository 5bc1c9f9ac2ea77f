// Checkpoints: the whole integrator state in one HDF5 file, so that a resumed run takes
// exactly the same steps as an uninterrupted one (same thread count) and ends bit-identical.
// The scalar state is described once, in checkpoint_fields, for writing and reading.
//
// On several processes the file is written and read in pieces: the particle datasets hold
// each process's store one after another in rank order (each gas first, the gas arrays the
// same way), rank 0 writing them one process at a time, and on resuming each process reads
// only its rows: its own again when as many processes resume, else an equal share, which the
// domains then redistribute. The particles' places in the order of one process (`origin`)
// travel with them, so snapshots and merging keep that order. With Restart:file_per_process
// each process writes its rows into a file of its own instead (restart/pieces.K/piece.R.hdf5,
// the same datasets), and restart.hdf5, written last, holds the state and names them; the
// rows are read from the pieces as from the one file.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <stdexcept>
#include <type_traits>

#include "atomic_file.hpp"
#include "error.hpp"
#include "hdf5_pieces.hpp"
#include "log.hpp"
#include "simulation.hpp"

namespace protogal {

namespace {

/// Version 7 may name a directory of pieces holding the particles (a file per process).
constexpr int32_t kCheckpointVersion = 7;
/// Version 5 wrote the particles of several processes whole, in the order of one process;
/// it reads as one piece.
constexpr int32_t kOldestReadable = 5;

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

template <class T>
std::vector<int32_t> widen(const std::vector<T>& v) {
  return std::vector<int32_t>(v.begin(), v.end());
}

/// The rows of a checkpoint's particle datasets that one process reads: `first` and `count`
/// of the particles, and of the gas arrays.
struct PieceRows {
  size_t first = 0, count = 0, gas_first = 0, gas_count = 0;
  bool own = false;  ///< the rows this process wrote (as many processes resume as wrote)
};

/// Each process's own rows when as many resume as wrote, otherwise an equal share of them.
/// Every writer's rows are gas first, so the gas rows before row x are, summed over the
/// writers, the part of each one's gas rows that lies before x.
PieceRows piece_rows(const std::vector<uint64_t>& rows, const std::vector<uint64_t>& gas_rows, int rank,
                     int processes) {
  const size_t n = size_t(std::accumulate(rows.begin(), rows.end(), uint64_t(0)));
  auto gas_before = [&](size_t x) {
    size_t at = 0, gas = 0;
    for (size_t w = 0; w < rows.size(); ++w) {
      gas += std::min(size_t(gas_rows[w]), x > at ? x - at : 0);
      at += rows[w];
    }
    return gas;
  };
  PieceRows mine;
  mine.own = processes > 1 && int(rows.size()) == processes;
  if (mine.own) {
    mine.first = size_t(std::accumulate(rows.begin(), rows.begin() + rank, uint64_t(0)));
    mine.count = rows[size_t(rank)];
  } else {
    mine.first = n * size_t(rank) / size_t(processes);
    mine.count = n * size_t(rank + 1) / size_t(processes) - mine.first;
  }
  mine.gas_first = gas_before(mine.first);
  mine.gas_count = gas_before(mine.first + mine.count) - mine.gas_first;
  return mine;
}

std::string pieces_directory(uint64_t k) { return "pieces." + std::to_string(k); }

/// Process `rank`'s file of a checkpoint written a file per process.
std::string piece_path(const std::string& checkpoint, const std::string& pieces, int rank) {
  return (std::filesystem::path(checkpoint).parent_path() / pieces / ("piece." + std::to_string(rank) + ".hdf5"))
      .string();
}

/// Removes the directories of pieces that neither the checkpoint nor its backup (nor a
/// damaged one kept aside) names; keeps them all when one of those cannot be read.
void remove_unnamed_pieces(const std::string& checkpoint) {
  namespace fs = std::filesystem;
  std::vector<std::string> named;
  for (const std::string& index : {checkpoint, checkpoint + ".bak", checkpoint + ".damaged"}) {
    if (!fs::exists(index)) continue;
    try {
      h5::Handle f = h5::open_file(index);
      h5::Handle g = h5::open_group(f.get(), "Particles", index);
      if (h5::attr_exists(g.get(), "pieces")) named.push_back(h5::read_attr_string(g.get(), "pieces", index));
    } catch (const std::exception&) {
      return;
    }
  }
  std::error_code ec;
  std::vector<fs::path> unnamed;
  for (const fs::directory_entry& e : fs::directory_iterator(fs::path(checkpoint).parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("pieces.", 0) == 0 && std::find(named.begin(), named.end(), name) == named.end())
      unnamed.push_back(e.path());
  }
  for (const fs::path& d : unnamed) fs::remove_all(d, ec);
}

/// The particle rows of a checkpoint, in the writers' order: the datasets of its Particles
/// group, or, written a file per process, the same datasets in each writer's piece. Reads
/// any run of rows of the whole from the files they lie in.
class CheckpointRows {
 public:
  CheckpointRows(hid_t group, const std::string& path, const std::string& where) : group_(group), where_(where) {
    if (!h5::attr_exists(group, "pieces")) {
      rows_ = {h5::dataset_shape(group, "id", where).rows};
      gas_rows_ = {h5::dataset_shape(group, "gas0", where).rows};
    } else {
      pieces_ = h5::read_attr_string(group, "pieces", where);
      path_ = path;
      rows_ = h5::read_attr_u64s(group, "rows_of_process", where);
      gas_rows_ = h5::read_attr_u64s(group, "gas_rows_of_process", where);
      if (rows_.size() != gas_rows_.size() || rows_.empty())
        throw InputError(where + ": the attributes rows_of_process and gas_rows_of_process should name as many "
                                 "pieces, at least one");
      files_.resize(rows_.size());
    }
  }
  size_t rows() const { return size_t(std::accumulate(rows_.begin(), rows_.end(), uint64_t(0))); }
  size_t gas_rows() const { return size_t(std::accumulate(gas_rows_.begin(), gas_rows_.end(), uint64_t(0))); }
  /// Whether the checkpoint holds dataset `name`.
  bool has(const std::string& name) { return h5::exists(piece(0), name); }
  /// Rows [first, first + count) of the dataset `name` (ncol values a row; of the gas arrays
  /// with `gas`), as double, uint64_t or int32_t.
  template <class T>
  std::vector<T> read(const std::string& name, size_t ncol, size_t first, size_t count, bool gas) {
    const std::vector<uint64_t>& rows = gas ? gas_rows_ : rows_;
    std::vector<T> out;
    for (size_t k = 0, at = 0; k < rows.size() && count > 0; at += rows[k], ++k) {
      const size_t lo = std::max(first, at), hi = std::min(first + count, at + size_t(rows[k]));
      if (lo >= hi) continue;
      const std::string& w = files_.empty() ? where_ : piece_where(k);
      std::vector<T> part;
      if constexpr (std::is_same_v<T, double>)
        part = h5::read_doubles(piece(k), name, rows[k], ncol, lo - at, hi - lo, w);
      else if constexpr (std::is_same_v<T, uint64_t>)
        part = h5::read_u64s(piece(k), name, rows[k], lo - at, hi - lo, w);
      else
        part = h5::read_i32s(piece(k), name, rows[k], lo - at, hi - lo, w);
      if (hi - lo == count) return part;  // all in one file: no second copy
      if (out.empty()) out.reserve(count * ncol);
      out.insert(out.end(), part.begin(), part.end());
    }
    return out;
  }

 private:
  /// The Particles group that holds piece k: the checkpoint's own, or piece k's file, opened
  /// when first read and checked to be that piece.
  hid_t piece(size_t k) {
    if (files_.empty()) return group_;
    Piece& p = files_[k];
    if (p.group.get() < 0) {
      const std::string w = piece_where(k);
      p.file = h5::open_file(piece_path(path_, pieces_, int(k)));
      p.group = h5::open_group(p.file.get(), "Particles", w);
      if (h5::read_attr_int(p.group.get(), "piece", w) != int64_t(k) ||
          h5::read_attr_int(p.group.get(), "pieces", w) != int64_t(rows_.size()))
        throw InputError(w + ": not piece " + std::to_string(k) + " of the " + std::to_string(rows_.size()) +
                         " the checkpoint names");
    }
    return p.group.get();
  }
  std::string piece_where(size_t k) const {
    std::string w(1, '\'');
    w += piece_path(path_, pieces_, int(k));
    return w += '\'';
  }

  struct Piece {
    h5::Handle file, group;
  };
  hid_t group_;
  std::string where_, path_, pieces_;
  std::vector<uint64_t> rows_, gas_rows_;
  std::vector<Piece> files_;  ///< empty: the rows are in the checkpoint's own group
};

}  // namespace

std::string Simulation::checkpoint_path() const { return out_dir_ + "/restart/restart.hdf5"; }

void Simulation::write_checkpoint() {
  sum_radiated();
  const double t0 = wall_seconds();
  const std::string path = checkpoint_path();
  const CheckpointLayout layout = checkpoint_layout();
  if (processes_.size() > 1 && checkpoint_per_process_) write_checkpoint_pieces(path, layout);
  else if (processes_.is_root()) write_named(path, [&] { write_checkpoint_file(path, "", layout); });
  else write_checkpoint_rows(nullptr, processes_);
  if (processes_.is_root()) remove_unnamed_pieces(path);
  timers_.io += wall_seconds() - t0;
  longest_write_ = std::max(longest_write_, wall_seconds() - t0);
  if (processes_.is_root()) log::info(log::format("t = %.6g: checkpoint %s", time(), path.c_str()));
}

void Simulation::write_checkpoint_pieces(const std::string& path, const CheckpointLayout& layout) {
  // A fresh directory for each checkpoint, so that the pieces of the one restart.hdf5 names
  // (and of its backup) are never written over: a kill leaves the old set or the new one.
  std::vector<uint64_t> fresh;  // rank 0's choice, 0 if it could not make the directory
  std::string error;
  if (processes_.is_root()) {
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    uint64_t k = 1;
    std::error_code ec;
    while (std::filesystem::exists(dir / pieces_directory(k), ec)) ++k;
    std::filesystem::create_directories(dir / pieces_directory(k), ec);
    if (ec) error = "cannot create '" + (dir / pieces_directory(k)).string() + "': " + ec.message();
    fresh.push_back(ec ? 0 : k);
  }
  const uint64_t k = processes_.all_gather(fresh).at(0);
  if (k == 0) throw InputError(error.empty() ? "rank 0 could not make a directory for the checkpoint's pieces" : error);
  const std::string pieces = pieces_directory(k);
  const std::string mine = piece_path(path, pieces, processes_.rank());
  static const ProcessGroup alone;
  try {
    write_named(mine, [&] {
      AtomicPath out(mine);
      {
        h5::Handle f = h5::create_file(out.temp());
        h5::Handle g = h5::create_group(f.get(), "Particles");
        h5::write_attr(g.get(), "piece", int32_t(processes_.rank()));
        h5::write_attr(g.get(), "pieces", int32_t(processes_.size()));
        write_checkpoint_rows(&g, alone);
        h5::finish_file(f);
      }
      out.commit();
    });
  } catch (const InputError& e) {
    error = e.what();
  }
  if (processes_.any(!error.empty()))
    throw InputError(error.empty() ? "another process could not write its piece of the checkpoint" : error);
  if (processes_.is_root()) {
    try {
      write_named(path, [&] { write_checkpoint_file(path, pieces, layout); });
    } catch (const InputError& e) {
      error = e.what();
    }
  }
  if (processes_.any(!error.empty()))
    throw InputError(error.empty() ? "rank 0 could not write the checkpoint " + path : error);
}

void Simulation::write_checkpoint_file(const std::string& path, const std::string& pieces,
                                       const CheckpointLayout& layout) {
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
    h5::Handle g = h5::create_group(f.get(), "Particles");
    if (pieces.empty()) write_checkpoint_rows(&g, processes_);
    else h5::write_attr(g.get(), "pieces", pieces);
    write_checkpoint_layout(g, layout);
    h5::finish_file(f);
  }
  out.commit_keeping_previous(path + ".bak");
}

void Simulation::write_checkpoint_rows(const h5::Handle* g, const ProcessGroup& writers) {
  const hid_t group = g ? g->get() : -1;
  const ParticleStore& p = snap_.particles;
  const size_t n = p.size(), ng = p.count(type_gas);
  // `mine` has a row for each particle, or for each gas particle (rows = ng).
  auto put = [&](const std::string& name, const auto& mine, size_t rows) {
    if (mine.size() != rows)
      throw std::logic_error(log::format("checkpoint: %zu rows of %s, expected %zu", mine.size(), name.c_str(), rows));
    if constexpr (std::is_same_v<typename std::decay_t<decltype(mine)>::value_type, Vec3>)
      h5::write_dataset_in_pieces(group, name, packed_doubles(mine), rows, 3, writers);
    else
      h5::write_dataset_in_pieces(group, name, mine.data(), rows, 1, writers);
  };
  put("type", widen(p.type), n);
  put("id", p.id, n);
  put("mass", p.mass, n);
  put("pos", p.pos, n);
  put("vel", p.vel, n);
  put("acc", p.acc, n);
  put("pot", p.pot, n);
  put("softening_class", widen(p.softening_class), n);
  put("time_bin", widen(p.time_bin), n);
  const std::vector<std::vector<double>*> gas = const_cast<ParticleStore&>(p).gas_arrays();
  for (size_t k = 0; k < gas.size(); ++k) put("gas" + std::to_string(k), *gas[k], ng);
  std::vector<uint64_t> begins(n);
  for (size_t i = 0; i < n; ++i) begins[i] = uint64_t(step_begin(i));
  put("step_begin", begins, n);
  put("step_end", std::vector<uint64_t>(step_end_.begin(), step_end_.end()), n);
  if (line_.comoving()) put("hydro_acc", hydro_acc_, ng);
  if (processes_.size() > 1) {  // where each particle stands in the order of one process, and its work
    put("origin", origin_, n);
    work_.resize(n, 0);
    put("work", work_, n);
  }
  if (gravity_.periodic_box() > 0) {
    put("pm_acc", gravity_.long_range_acc(), n);
    put("pm_pot", gravity_.long_range_pot(), n);
  }
}

Simulation::CheckpointLayout Simulation::checkpoint_layout() const {
  if (processes_.size() == 1) return {};
  const ParticleStore& p = snap_.particles;
  return {processes_.all_gather(std::vector<uint64_t>{p.size()}),
          processes_.all_gather(std::vector<uint64_t>{p.count(type_gas)})};
}

void Simulation::write_checkpoint_layout(const h5::Handle& g, const CheckpointLayout& layout) const {
  if (layout.rows.empty()) return;
  const hid_t group = g.get();
  h5::write_attr(group, "processes", int32_t(processes_.size()));
  h5::write_attr(group, "rows_of_process", layout.rows);
  h5::write_attr(group, "gas_rows_of_process", layout.gas_rows);
  // The cut, so that as many processes resuming send the crossers where this run would.
  const KeyCube& c = domain_.cube();
  h5::write_attr(group, "domain_starts", domain_.starts());
  h5::write_attr(group, "domain_cube",
                 std::vector<double>{c.lo[0], c.lo[1], c.lo[2], c.centre[0], c.centre[1], c.centre[2], c.side});
}

void Simulation::resume() {
  resumed_ = true;
  resume_whole();
  keep_own_domain();
}

void Simulation::resume_whole() {
  const std::string path = checkpoint_path(), backup = path + ".bak";
  // Each process reads its own rows, so a damage may show on some processes only; all turn
  // to the previous checkpoint together, and the tables are cut back only once they have.
  std::string damage;
  RunOutputs::Lengths lengths;
  try {
    lengths = resume_from(path);
  } catch (const InputError& e) {
    damage = e.what();
  }
  if (processes_.any(!damage.empty())) {
    // Rank 0 tells the first damage in rank order.
    std::vector<char> text(damage.begin(), damage.end());
    text.push_back('\0');
    const std::vector<char> all = processes_.gather(text);
    for (size_t at = 0; at < all.size(); at += std::strlen(&all[at]) + 1)
      if (all[at] != '\0') {
        damage = &all[at];
        break;
      }
    if (damage.empty()) damage = "'" + path + "': damaged in another process's rows";
    if (!std::filesystem::exists(backup)) throw InputError(damage);
    if (processes_.is_root()) {
      // The damaged file is kept aside for a look, and the previous checkpoint takes its name,
      // so the next one keeps a good file as its backup.
      std::error_code ec;
      std::filesystem::rename(path, path + ".damaged", ec);
      std::filesystem::create_hard_link(backup, path, ec);
      if (ec) std::filesystem::copy_file(backup, path, ec);
      log::warn(damage + "; resuming from the previous checkpoint (the damaged file is now " + path + ".damaged)");
    }
    processes_.any(false);  // every process reads the file rank 0 put in place
    lengths = resume_from(path);
  }
  outputs_.resume(units_, merging_.enabled, lengths);
  outputs_.progress().start(log::format("resumed from %s at %s, step %llu", path.c_str(),
                                        line_.span(time()).c_str(), static_cast<unsigned long long>(st_.step)));
}

RunOutputs::Lengths Simulation::resume_from(const std::string& path) {
  const std::string w = "'" + path + "'";
  h5::Handle f = h5::open_file(path);
  h5::Handle s = h5::open_group(f.get(), "State", path);
  const int64_t version = h5::read_attr_int(s.get(), "CheckpointVersion", w);
  if (version < kOldestReadable || version > kCheckpointVersion)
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
  read_checkpoint_particles(g, path);
  return lengths;
}

void Simulation::read_checkpoint_particles(const h5::Handle& group, const std::string& path) {
  const hid_t g = group.get();
  const std::string w = "'" + path + "'";
  CheckpointRows source(g, path, w);
  const size_t n = source.rows(), ng_all = source.gas_rows();
  // The writers' pieces; one piece from one process, or from version 5 (written whole).
  std::vector<uint64_t> rows{n}, gas_rows{ng_all};
  if (h5::attr_exists(g, "rows_of_process")) {
    rows = h5::read_attr_u64s(g, "rows_of_process", w);
    gas_rows = h5::read_attr_u64s(g, "gas_rows_of_process", w);
    if (rows.size() != gas_rows.size() || std::accumulate(rows.begin(), rows.end(), uint64_t(0)) != n ||
        std::accumulate(gas_rows.begin(), gas_rows.end(), uint64_t(0)) != ng_all)
      throw InputError(w + ": the attributes rows_of_process and gas_rows_of_process do not add up to the " +
                       std::to_string(n) + " rows of the particles and " + std::to_string(ng_all) + " of the gas");
  }
  const PieceRows mine = piece_rows(rows, gas_rows, processes_.rank(), processes_.size());
  const size_t m = mine.count;
  auto rows_of = [&](const char* name) { return source.read<uint64_t>(name, 1, mine.first, m, false); };
  auto ints_of = [&](const char* name) { return source.read<int32_t>(name, 1, mine.first, m, false); };
  const bool has_origin = source.has("origin");
  std::vector<uint64_t> origin = has_origin ? rows_of("origin") : std::vector<uint64_t>(m);
  if (!has_origin) std::iota(origin.begin(), origin.end(), uint64_t(mine.first));
  const std::vector<int32_t> types = ints_of("type");
  // The rows into the store's order, that of one process (gas first); a process's own rows
  // are in it already. gas_row: each row's place in the gas arrays read.
  std::vector<size_t> order(m), gas_row(m, 0);
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return origin[a] < origin[b]; });
  size_t ng = 0;
  for (size_t j = 0; j < m; ++j)
    if (types[j] == type_gas) gas_row[j] = ng++;
  if (ng != mine.gas_count)
    throw InputError(w + ": rows " + std::to_string(mine.first) + "-" + std::to_string(mine.first + m) + " hold " +
                     std::to_string(ng) + " gas particles, but the gas arrays give them " +
                     std::to_string(mine.gas_count));
  for (size_t s = 0; s < m; ++s)
    if ((types[order[s]] == type_gas) != (s < ng))
      throw InputError(w + ": the gas particles do not come first in the order of the dataset origin");
  ParticleStore& p = snap_.particles;
  p = ParticleStore{};
  p.resize(m, ng);
  // Puts a dataset's rows of this process (the gas arrays' rows for gas) in store order.
  auto place = [&](auto& to, const auto& from, bool gas) {
    for (size_t s = 0; s < to.size(); ++s) {
      using T = typename std::decay_t<decltype(to)>::value_type;
      to[s] = static_cast<T>(from[gas ? gas_row[order[s]] : order[s]]);
    }
  };
  auto doubles = [&](const std::string& name, std::vector<double>& to, bool gas) {
    place(to, gas ? source.read<double>(name, 1, mine.gas_first, ng, true) : source.read<double>(name, 1, mine.first, m, false),
          gas);
  };
  auto vectors = [&](const std::string& name, std::vector<Vec3>& to, bool gas) {
    const std::vector<double> flat = gas ? source.read<double>(name, 3, mine.gas_first, ng, true)
                                         : source.read<double>(name, 3, mine.first, m, false);
    for (size_t s = 0; s < to.size(); ++s) {
      const size_t j = gas ? gas_row[order[s]] : order[s];
      to[s] = Vec3(flat[3 * j], flat[3 * j + 1], flat[3 * j + 2]);
    }
  };
  place(p.type, types, false);
  place(p.id, rows_of("id"), false);
  doubles("mass", p.mass, false);
  vectors("pos", p.pos, false);
  vectors("vel", p.vel, false);
  vectors("acc", p.acc, false);
  doubles("pot", p.pot, false);
  place(p.softening_class, ints_of("softening_class"), false);
  place(p.time_bin, ints_of("time_bin"), false);
  const std::vector<std::vector<double>*> gas = p.gas_arrays();
  for (size_t k = 0; k < gas.size(); ++k) doubles("gas" + std::to_string(k), *gas[k], true);
  std::vector<int64_t> begins(m);
  step_end_.resize(m);
  step_span_.resize(m);
  place(begins, rows_of("step_begin"), false);
  place(step_end_, rows_of("step_end"), false);
  for (size_t s = 0; s < m; ++s) {
    try {
      step_span_[s] = step_span(begins[s], step_end_[s]);
    } catch (const std::logic_error&) {
      throw InputError(w + ": step_begin " + std::to_string(begins[s]) + " and step_end " + std::to_string(step_end_[s]) +
                       " of a particle are no step of the block hierarchy (one beginning on a multiple of a power of "
                       "two of ticks at least as long)");
    }
  }
  work_.assign(m, 0);
  if (source.has("work")) place(work_, rows_of("work"), false);
  origin_.clear();
  if (processes_.size() > 1) {
    origin_.resize(m);
    place(origin_, origin, false);
  }
  resumed_own_rows_ = mine.own;
  if (mine.own) {
    // Without the cut it was written with (older checkpoints), the domains are cut afresh.
    if (!h5::attr_exists(g, "domain_starts")) resumed_own_rows_ = false;
    else {
      const std::vector<uint64_t> starts = h5::read_attr_u64s(g, "domain_starts", w);
      const std::vector<double> c = h5::read_attr_doubles(g, "domain_cube", w);
      if (c.size() != 7 || starts.size() != rows.size() + 1 || !(c[6] > 0 && std::isfinite(c[6])))
        throw InputError(w + ": the attributes domain_starts and domain_cube should hold " +
                         std::to_string(rows.size() + 1) + " keys and 7 values, the last the cube's side (> 0)");
      KeyCube cube;
      for (int d = 0; d < 3; ++d) {
        cube.lo[d] = c[size_t(d)];
        cube.centre[d] = c[size_t(3 + d)];
      }
      cube.side = c[6];
      try {
        domain_ = Domain::with_cuts(cube, starts);
      } catch (const std::invalid_argument& e) {
        throw InputError(w + ": attribute domain_starts: " + e.what());
      }
    }
  }
  p.check_consistent();
  snap_.header.units = units_;
  setup_hydro();
  if (line_.comoving()) vectors("hydro_acc", hydro_acc_, true);
  if (gravity_.periodic_box() > 0) {
    std::vector<Vec3> long_acc(m);
    std::vector<double> long_pot(m);
    vectors("pm_acc", long_acc, false);
    doubles("pm_pot", long_pot, false);
    gravity_.restore_long_range(std::move(long_acc), std::move(long_pot));
  }
}

}  // namespace protogal
