// The integrator on several processes (issue 15): each process evolves the particles of its
// domain (core/domain), gravity sums across the processes (Gravity::compute with the
// group), SPH computes on each process's gas and copies of the others' gas near it
// (gas_halo). After every drift the particles that crossed into another domain go to its
// owner (send_crossers_to_owners), so each process's tree holds its domain's cells only;
// snapshots and checkpoints are written by rank 0 one process's particles at a
// time (core/hdf5_pieces), and each process pairs its gas that may merge beside copies of
// the others' near it, in rounds that give one process's pairs. In periodic boxes the mesh of
// TreePM takes every process's particles (Gravity::compute).
#include <algorithm>
#include <numeric>

#include "clock.hpp"
#include "domain.hpp"
#include "kernel.hpp"
#include "error.hpp"
#include "log.hpp"
#include "simulation.hpp"

namespace protogal {

namespace {

/// Everything the integrator keeps of a particle, for moving and gathering it.
struct ParticleRecord {
  uint64_t origin, id;
  double mass, pos[3], vel[3], acc[3], pot;
  double gas[8];        ///< gas: ParticleStore::gas_arrays() in order
  double hydro_acc[3];  ///< gas in comoving runs: the hydrodynamic part of acc
  double long_acc[3], long_pot;  ///< TreePM: the held long-range part
  int64_t step_begin, step_end;
  uint64_t work;    ///< gravity interactions since the last cut
  int32_t process;  ///< the process that holds it
  uint8_t type, softening_class;
  int8_t time_bin;
};

/// The integrator's arrays beside the store that move with the particles (empty where the
/// run has none): read from a process's, or filled for the store records make.
struct Beside {
  std::vector<Vec3> hydro_acc;  ///< gas in comoving runs
  std::vector<Vec3> long_acc;   ///< TreePM, once the mesh has acted
  std::vector<double> long_pot;
};

/// The same arrays where they are held (the simulator's and gravity's), read in place: a
/// copy would hold 24 bytes a gas particle and 32 a particle more while records are made.
struct BesideView {
  const std::vector<Vec3>& hydro_acc;
  const std::vector<Vec3>& long_acc;
  const std::vector<double>& long_pot;
};

ParticleRecord record_of(const ParticleStore& p, const BesideView& side, size_t i, uint64_t origin, int64_t begin,
                         int64_t end, int process, uint64_t work = 0) {
  ParticleRecord r{};
  r.work = work;
  if (p.type[i] == type_gas) {
    const auto gas = const_cast<ParticleStore&>(p).gas_arrays();
    for (size_t k = 0; k < gas.size(); ++k) r.gas[k] = (*gas[k])[i];
    if (i < side.hydro_acc.size())
      for (int d = 0; d < 3; ++d) r.hydro_acc[d] = side.hydro_acc[i][d];
  }
  if (i < side.long_acc.size()) {
    for (int d = 0; d < 3; ++d) r.long_acc[d] = side.long_acc[i][d];
    r.long_pot = side.long_pot[i];
  }
  r.origin = origin;
  r.process = process;
  r.id = p.id[i];
  r.mass = p.mass[i];
  for (int d = 0; d < 3; ++d) {
    r.pos[d] = p.pos[i][d];
    r.vel[d] = p.vel[i][d];
    r.acc[d] = p.acc[i][d];
  }
  r.pot = p.pot[i];
  r.step_begin = begin;
  r.step_end = end;
  r.type = p.type[i];
  r.softening_class = p.softening_class[i];
  r.time_bin = p.time_bin[i];
  return r;
}

/// Writes a record's particle (not its ticks nor where it lives) into particle i of `p`;
/// gas fields where i is gas.
void put_record(const ParticleRecord& r, ParticleStore& p, size_t i) {
  p.id[i] = r.id;
  p.mass[i] = r.mass;
  p.pos[i] = Vec3(r.pos[0], r.pos[1], r.pos[2]);
  p.vel[i] = Vec3(r.vel[0], r.vel[1], r.vel[2]);
  p.acc[i] = Vec3(r.acc[0], r.acc[1], r.acc[2]);
  p.pot[i] = r.pot;
  p.type[i] = r.type;
  p.softening_class[i] = r.softening_class;
  p.time_bin[i] = r.time_bin;
  if (r.type != type_gas) return;
  const auto gas = p.gas_arrays();
  for (size_t k = 0; k < gas.size(); ++k) (*gas[k])[i] = r.gas[k];
}

/// A store and the step ticks from records sorted by origin (so gas first), and the arrays
/// beside it: hydro_acc in comoving runs, the long-range part where the mesh has acted (`held`).
void store_from(const std::vector<ParticleRecord>& recs, bool comoving, bool held, ParticleStore& p, Beside& side,
                std::vector<int8_t>& span, std::vector<int64_t>& end, std::vector<uint64_t>* origin,
                std::vector<uint64_t>* work = nullptr) {
  size_t ng = 0;
  while (ng < recs.size() && recs[ng].type == type_gas) ++ng;
  p = ParticleStore{};
  p.resize(recs.size(), ng);
  side.hydro_acc.assign(comoving ? ng : 0, Vec3::Zero());
  for (size_t i = 0; i < ng && comoving; ++i)
    side.hydro_acc[i] = Vec3(recs[i].hydro_acc[0], recs[i].hydro_acc[1], recs[i].hydro_acc[2]);
  side.long_acc.assign(held ? recs.size() : 0, Vec3::Zero());
  side.long_pot.assign(held ? recs.size() : 0, 0.0);
  for (size_t i = 0; i < recs.size() && held; ++i) {
    side.long_acc[i] = Vec3(recs[i].long_acc[0], recs[i].long_acc[1], recs[i].long_acc[2]);
    side.long_pot[i] = recs[i].long_pot;
  }
  span.resize(recs.size());
  end.resize(recs.size());
  if (origin) origin->resize(recs.size());
  if (work) work->resize(recs.size());
  for (size_t i = 0; i < recs.size(); ++i) {
    const ParticleRecord& r = recs[i];
    put_record(r, p, i);
    span[i] = step_span(r.step_begin, r.step_end);
    end[i] = r.step_end;
    if (origin) (*origin)[i] = r.origin;
    if (work) (*work)[i] = r.work;
  }
}

bool by_origin(const ParticleRecord& a, const ParticleRecord& b) { return a.origin < b.origin; }

}  // namespace

void Simulation::keep_own_domain() {
  if (processes_.size() == 1) return;
  ParticleStore& p = snap_.particles;
  const size_t total = total_particles();
  if (total < size_t(processes_.size()))
    throw InputError(log::format("%zu particles cannot be shared by %d processes", total, processes_.size()));
  if (!resumed_) {  // initial conditions: the steps are chosen after the first forces
    empty_steps(p.size(), 0);
  }
  // A checkpoint's own rows are the domains it was written with, so a resumed run takes the
  // steps of an uninterrupted one; any other share moves to its owners, the domains cut by
  // the work the checkpoint measured.
  if (!resumed_own_rows_) redistribute();
  if (processes_.any(p.size() == 0))
    throw InputError(log::format("%zu particles leave a process of %d without any", total_particles(),
                                 processes_.size()));
  has_gas_ = processes_.any(has_gas_);  // every process takes part in the SPH exchanges, gas or none
  now_.resize(p.count(type_gas));
}

void Simulation::order_store_along_curve() {
  ParticleStore& p = snap_.particles;
  const size_t n = p.size();
  // In the cube the domains are cut in (redistribute's), so that one process's order is that
  // of any number of processes' domains one after the other. Ties go by the present place:
  // the file's order, or on several processes the whole store's.
  sort_along_curve(p, processes_);
  if (processes_.size() == 1) return;
  // The domains are runs of the curve in rank order, and no key is split between two, so the
  // whole store's order is by type, then rank, then this order: each particle's place there
  // from every process's count of each type.
  const std::array<uint64_t, num_types> mine = p.counts();
  const std::vector<uint64_t> all = processes_.all_gather(std::vector<uint64_t>(mine.begin(), mine.end()));
  const int R = processes_.size(), me = processes_.rank();
  std::array<uint64_t, num_types> first{};  // the whole store's place of this process's first of each type
  uint64_t before = 0;
  for (int t = 0; t < num_types; ++t) {
    first[size_t(t)] = before;
    for (int r = 0; r < R; ++r) {
      if (r < me) first[size_t(t)] += all[size_t(r) * num_types + size_t(t)];
      before += all[size_t(r) * num_types + size_t(t)];
    }
  }
  for (size_t i = 0; i < n; ++i) origin_[i] = first[p.type[i]]++;
}

void Simulation::redistribute() {
  if (processes_.size() == 1) return;
  ScopedTimer t(timers_.domains);
  const ParticleStore& p = snap_.particles;
  work_.resize(p.size(), 0);
  // The particles' cube with room to move in, whose cells below the top are those of the
  // particles' cube, which one process builds its tree in (in a periodic box too).
  const KeyCube cube = KeyCube::around(p.pos, 0, processes_).doubled();
  std::vector<int> dest(p.size());
  {  // the keys and weights gone before the particles travel
    std::vector<uint64_t> keys(p.size()), weight(p.size());
    for (size_t i = 0; i < p.size(); ++i) {
      keys[i] = cube.key(p.pos[i]);
      weight[i] = 1 + work_[i];
    }
    domain_ = Domain::balanced(cube, keys, weight, processes_);
    for (size_t i = 0; i < p.size(); ++i) dest[i] = domain_.owner(keys[i]);
  }
  send_particles(std::move(dest));
  work_.assign(snap_.particles.size(), 0);  // the next cut weighs the work done from now on
  ++rebalances_;
}

void Simulation::send_crossers_to_owners() {
  if (processes_.size() == 1) return;
  const ParticleStore& p = snap_.particles;
  const KeyCube& cube = domain_.cube();
  std::vector<int> dest(p.size());
  std::vector<uint64_t> leaving_outside{0, 0};  // crossers, and particles outside the cube
  {
    ScopedTimer t(timers_.domains);
    for (size_t i = 0; i < p.size(); ++i) {
      dest[i] = domain_.owner(cube.key(p.pos[i]));
      leaving_outside[0] += dest[i] != processes_.rank();
      for (int d = 0; d < 3; ++d)
        leaving_outside[1] += !(p.pos[i][d] >= cube.lo[d] && p.pos[i][d] < cube.lo[d] + cube.side);
    }
    processes_.sum(leaving_outside);
  }
  if (leaving_outside[1] > 0) {
    redistribute();  // the cube no longer holds every particle: a new cube and cut
    return;
  }
  if (leaving_outside[0] == 0) return;
  ScopedTimer t(timers_.domains);
  send_particles(std::move(dest));
  crossers_sent_ += leaving_outside[0];
}

void Simulation::send_particles(std::vector<int> dest) {
  // The leavers travel in rounds (Processes:records_per_round, by default an eighth of the
  // store a process), so that a cut that moves most particles, as the first does from the
  // file's equal shares, holds records of that many at once, not of every leaver.
  const int me = processes_.rank();
  auto leavers = [&] { return size_t(std::count_if(dest.begin(), dest.end(), [me](int d) { return d != me; })); };
  auto round_size = [&] {
    return records_per_round_ > 0 ? records_per_round_ : std::max<size_t>(4096, snap_.particles.size() / 8);
  };
  // What the last force computation built over the old store is made afresh over the new
  // one. Where more than a 64th of the store leaves it is freed first, so that the records
  // do not come on top of it (and the state does not keep the room of a larger share of
  // gas); the few crossers of a step leave its arrays to the next force computation, which
  // refills them without new pages.
  if (leavers() > snap_.particles.size() / 64) free_force_structures();
  for (;;) {
    const size_t leaving = leavers();
    if (!processes_.any(leaving > 0)) break;
    send_particles_round(dest, std::min(leaving, round_size()));
  }
  const size_t ng = snap_.particles.count(type_gas);
  now_.reserve(ng);  // exactly: a growing resize alone may double every array
  now_.resize(ng);   // predict_gas fills it before it is read
}

void Simulation::free_force_structures() {
  tree_ = Octree{};
  halo_.release();
  now_ = SphState{};
}

void Simulation::send_particles_round(std::vector<int>& dest, size_t batch) {
  ParticleStore& p = snap_.particles;
  const size_t n = p.size(), ng = p.count(type_gas);
  const int me = processes_.rank();
  work_.resize(n, 0);
  if (line_.comoving()) hydro_acc_.resize(ng, Vec3::Zero());
  // The mesh's held part travels with its particles where any process holds one; it is
  // gathered like the store's arrays and given back to gravity at the end.
  std::vector<Vec3> long_acc;
  std::vector<double> long_pot;
  gravity_.take_long_range(long_acc, long_pot);
  const bool held = processes_.any(!long_acc.empty());
  if (held) {
    long_acc.resize(n, Vec3::Zero());
    long_pot.resize(n, 0.0);
  }
  const BesideView here{hydro_acc_, long_acc, long_pot};
  // Only the first `batch` leavers travel, as records; the others stay in their arrays,
  // the later leavers until a later round.
  std::vector<uint8_t> leaves(n, 0);
  std::vector<ParticleRecord> out;
  std::vector<int> to;
  out.reserve(batch);  // made at their number: records growing by copies were most of a round's time
  to.reserve(batch);
  for (size_t i = 0; i < n && to.size() < batch; ++i)
    if (dest[i] != me) {
      leaves[i] = 1;
      out.push_back(record_of(p, here, i, origin_[i], step_begin(i), step_end_[i], me, work_[i]));
      to.push_back(dest[i]);
    }
  std::vector<size_t> from;
  std::vector<ParticleRecord> in = send_to_owners(std::move(out), to, processes_, &from);
  if (to.empty() && in.empty()) {  // this process keeps its store as it is
    gravity_.restore_long_range(std::move(long_acc), std::move(long_pot));
    return;
  }
  merge_runs(in, from, by_origin);
  ParticleStore arrived;
  Beside arrived_side;
  std::vector<int8_t> span;
  std::vector<int64_t> end;
  std::vector<uint64_t> origin, work;
  store_from(in, line_.comoving(), held, arrived, arrived_side, span, end, &origin, &work);
  // The new store in origin order, a bit for each of its places: an arrival's or a staying
  // particle's (in their old order). Gas comes first in both, so the gas is a prefix of it.
  std::vector<bool> arrives;
  arrives.reserve(n - to.size() + in.size());
  size_t a = 0, gas = 0;
  for (size_t i = 0; i < n; ++i) {
    if (leaves[i]) continue;
    for (; a < in.size() && origin[a] < origin_[i]; ++a) arrives.push_back(true);
    arrives.push_back(false);
  }
  arrives.resize(arrives.size() + (in.size() - a), true);
  for (size_t i = 0; i < ng; ++i) gas += !leaves[i];
  gas += arrived.count(type_gas);
  // Each array (its old length; `theirs` the arrivals within its first `count` places) in
  // place, with no second copy: the staying entries closed up in their order, then the
  // arrivals merged in from the back.
  auto gather = [&](auto& mine, const auto& theirs, size_t count) {
    const size_t before = mine.size();
    size_t kept = 0;
    for (size_t i = 0; i < mine.size(); ++i)
      if (!leaves[i]) mine[kept++] = mine[i];
    // Room for a sixteenth more where it grows: a process that takes in a step's few
    // crossers copied every array into new pages each time (a growing resize alone would
    // double it). Room never written takes no memory (glibc maps arrays this large alone).
    if (count > mine.capacity()) mine.reserve(count + count / 16);
    mine.resize(count);
    size_t arrival = theirs.size();
    for (size_t j = count; j-- > 0;) mine[j] = arrives[j] ? theirs[--arrival] : mine[--kept];
    // One that lost more than a 64th of its entries (a cut, not a step's crossers) gives
    // back the pages it wrote and no longer uses.
    if (count < before - before / 64) mine.shrink_to_fit();
  };
  const size_t total = arrives.size();
  // A store that outgrows its room copies each array in turn; that copy is not to come on
  // top of the tree and the gas state.
  if (total > p.pos.capacity() || gas > p.internal_energy.capacity()) free_force_structures();
  // A kept tree's order in the new places: the next build sorts from it, not every key afresh.
  if (tree_.size() == n) {
    std::vector<uint32_t> new_index(n, UINT32_MAX);
    for (size_t j = 0, i = 0; j < total; ++j) {
      if (arrives[j]) continue;
      while (leaves[i]) ++i;
      new_index[i++] = static_cast<uint32_t>(j);
    }
    tree_.renumber(new_index, total);
  }
  p.zip_arrays(arrived, [&](auto& mine, const auto& theirs, bool gas_only) { gather(mine, theirs, gas_only ? gas : total); });
  gather(step_span_, span, total);
  gather(step_end_, end, total);
  gather(origin_, origin, total);
  gather(work_, work, total);
  gather(dest, std::vector<int>(in.size(), me), total);  // the arrivals are home
  if (line_.comoving()) gather(hydro_acc_, arrived_side.hydro_acc, gas);
  if (held) {
    gather(long_acc, arrived_side.long_acc, total);
    gather(long_pot, arrived_side.long_pot, total);
  }
  gravity_.restore_long_range(std::move(long_acc), std::move(long_pot));
  p.check_consistent();
}

void Simulation::rebalance_if_needed() {
  work_.resize(snap_.particles.size(), 0);
  uint64_t mine = 0;
  for (uint64_t w : work_) mine += w;
  const std::vector<uint64_t> all = processes_.all_gather(std::vector<uint64_t>{mine});
  const double mean = double(std::accumulate(all.begin(), all.end(), uint64_t(0))) / double(all.size());
  const double busiest = double(*std::max_element(all.begin(), all.end()));
  if (mean > 0 && busiest <= (1 + imbalance_limit_) * mean) {
    std::fill(work_.begin(), work_.end(), 0);  // balanced: measure the next top step afresh
    return;
  }
  redistribute();
}

namespace {
/// The halo's boxes: tree nodes of at most this many particles (and at least a group's).
int halo_box_particles(size_t n) { return std::max(32, int(n / 256)); }

/// Merging: for each other process, this process's candidates within reach of its own
/// (`boxes`: each process's box around its candidates and their largest 4h, 7 values a
/// process, 0 reach for none); `copied_origins` the origins of those copied anywhere, in
/// origin order.
std::vector<std::vector<ParticleRecord>> copies_within_reach(const std::vector<ParticleRecord>& mine,
                                                             const std::vector<double>& boxes, int me, double box,
                                                             std::vector<uint64_t>& copied_origins) {
  const size_t R = boxes.size() / 7;
  std::vector<std::vector<ParticleRecord>> copies(R);
  std::vector<uint8_t> copied(mine.size(), 0);
  for (size_t q = 0; q < R; ++q) {
    const double* b = &boxes[7 * q];
    if (int(q) == me || !(b[6] > 0)) continue;
    for (size_t m = 0; m < mine.size(); ++m) {
      const ParticleRecord& r = mine[m];
      double g2 = 0;
      for (int d = 0; d < 3; ++d) {
        const double c = 0.5 * (b[d] + b[3 + d]), half = 0.5 * (b[3 + d] - b[d]);
        const double g = std::max(0.0, std::fabs(nearest_image(r.pos[d] - c, box)) - half);
        g2 += g * g;
      }
      if (g2 < b[6] * b[6]) {
        copies[q].push_back(r);
        copied[m] = 1;
      }
    }
  }
  copied_origins.clear();
  for (size_t m = 0; m < mine.size(); ++m)
    if (copied[m]) copied_origins.push_back(mine[m].origin);
  return copies;
}

/// Every process's pairs on rank 0 in the order one process makes them, that of their
/// searches (by the proposer's h, then origin): merges.csv's order.
std::vector<MergeRecord> in_one_process_order(const std::vector<MergeRecord>& made,
                                              const std::vector<uint32_t>& proposer, const std::vector<double>& h,
                                              const std::vector<uint64_t>& origin, const ProcessGroup& processes) {
  struct Keyed {
    double h;
    uint64_t origin;
    MergeRecord record;
  };
  std::vector<Keyed> keyed;
  for (size_t m = 0; m < made.size(); ++m) keyed.push_back({h[proposer[m]], origin[proposer[m]], made[m]});
  std::vector<Keyed> every = processes.gather(keyed);
  std::sort(every.begin(), every.end(),
            [](const Keyed& x, const Keyed& y) { return x.h < y.h || (x.h == y.h && x.origin < y.origin); });
  std::vector<MergeRecord> records;
  for (const Keyed& k : every) records.push_back(k.record);
  return records;
}
}  // namespace

HydroStats Simulation::density_on_processes(const std::vector<uint32_t>& gas) {
  ParticleStore& p = snap_.particles;
  const size_t ng = p.count(type_gas);
  const int box_particles = halo_box_particles(p.size());
  // Gas without h yet (foreign initial conditions) starts from its process's mean density.
  const double h_start = ng > 0 ? starting_smoothing_length(p, ng, hydro_.neighbours) : 0;
  auto h_in = [h_start](const std::vector<double>& h) {
    return [&h, h_start](uint32_t i) { return h[i] > 0 ? h[i] : h_start; };
  };
  // The halo reaches a quarter beyond each box's largest kernel, so that h may grow that
  // much in its iteration; where a kernel ends beyond its box's reach the pass is repeated
  // with every reach grown, as the solution there lacked neighbours.
  // A repeated pass starts again from the predicted h, which the halo shares with now_.
  double scale = 1.25;
  std::vector<double> h_predicted(gas.size());
  for (size_t a = 0; a < gas.size(); ++a) h_predicted[a] = now_.h[gas[a]];
  HydroStats hs;
  for (int attempt = 0;; ++attempt) {
    if (attempt > 0)
      for (size_t a = 0; a < gas.size(); ++a) now_.h[gas[a]] = h_predicted[a];
    const std::vector<GasTargetBox> boxes = gas_target_boxes(p, tree_, gas, box_particles, scale, h_in(now_.h));
    halo_.exchange(p, now_, tree_, boxes, false, processes_);
    if (!gas.empty()) hs = sph_density(p, tree_, gas, hydro_, frame_, now_, &halo_.tree);
    const std::vector<GasTargetBox> needed = gas_target_boxes(p, tree_, gas, box_particles, 1.0, h_in(now_.h));
    std::vector<double> short_by{1.0};
    for (size_t b = 0; b < boxes.size(); ++b) short_by[0] = std::max(short_by[0], needed[b].radius / boxes[b].radius);
    processes_.max(short_by);
    if (short_by[0] <= 1) break;
    if (attempt == 10)
      throw std::runtime_error(log::format("t = %g: the SPH halo of the other processes' gas still falls short of "
                                           "the smoothing lengths (by %.3g) after %d attempts", time(), short_by[0],
                                           attempt + 1));
    scale *= 1.1 * short_by[0];
  }
  hs.not_converged = processes_.sum(hs.not_converged);
  return hs;
}

void Simulation::forces_on_processes(const std::vector<uint32_t>& gas) {
  ParticleStore& p = snap_.particles;
  const std::vector<GasTargetBox> boxes =
      gas_target_boxes(p, tree_, gas, halo_box_particles(p.size()), 1.0, [&](uint32_t i) { return now_.h[i]; });
  halo_.exchange(p, now_, tree_, boxes, true, processes_);
  const size_t own = halo_.own();
  SphForceTerms terms;
  terms.resize(halo_.size(), hydro_.balsara);
  update_equation_of_state(now_, 0, own, p.velocity_divergence.data(), p.velocity_curl.data(), p.grad_h_omega.data(),
                           hydro_, terms);
  update_equation_of_state(now_, own, halo_.size() - own, halo_.divergence.data(), halo_.curl.data(),
                           halo_.omega.data(), hydro_, terms);
  std::vector<uint32_t> pairs;
  if (!gas.empty())
    sph_forces(p, halo_.neighbours(tree_), gas, hydro_, frame_, now_, terms, &pairs,
               frame_.comoving ? &hydro_acc_ : nullptr);
  work_.resize(p.size(), 0);
  for (size_t a = 0; a < gas.size(); ++a) work_[gas[a]] += pairs[a];  // SPH's share of the work the domains are cut by
}

std::vector<Wakeup> Simulation::limit_timesteps_on_processes() {
  ParticleStore& p = snap_.particles;
  const int64_t tick = line_.tick();
  std::vector<int8_t> bins;
  std::vector<int64_t> ends;
  halo_.bins_of_ghosts(p.time_bin, step_end_, bins, ends, processes_);
  const std::vector<Wakeup> halo_woken =
      limit_neighbour_steps(bins,
                            [&](const PairListVisitor& visit) {
                              for_each_pair_list(p, halo_.neighbours(tree_), active_gas_, now_.h, visit);
                            },
                            ends, tick, hydro_.max_level_difference, bins.size());
  for (uint32_t i : active_gas_) p.time_bin[i] = bins[i];
  // Sleeping particles of other processes go to their owners; each takes the shortest step
  // any process asks of it.
  std::vector<std::pair<uint32_t, int8_t>> wanted, theirs;
  for (const Wakeup& w : halo_woken)
    (w.particle < halo_.own() ? wanted : theirs).emplace_back(w.particle, w.bin);
  for (const auto& w : halo_.to_owners(theirs, processes_)) wanted.push_back(w);
  std::sort(wanted.begin(), wanted.end(), [](const auto& a, const auto& b) {
    return a.first < b.first || (a.first == b.first && a.second > b.second);
  });
  std::vector<Wakeup> woken;
  for (size_t k = 0; k < wanted.size(); ++k) {
    if (k > 0 && wanted[k].first == wanted[k - 1].first) continue;
    const auto [j, bin] = wanted[k];
    const int64_t new_end = next_boundary(bin, tick);
    if (new_end < step_end_[j]) woken.push_back({j, bin, new_end});
  }
  return woken;
}

Vec3 Simulation::centre_of_mass() const {
  const auto [mx, m] = snap_.particles.mass_moment();
  std::vector<double> sums = {mx[0], mx[1], mx[2], m};
  processes_.sum_in_rank_order(sums);
  if (!(sums[3] > 0)) return Vec3::Zero();
  return Vec3(sums[0], sums[1], sums[2]) / sums[3];
}

size_t Simulation::total_particles() const { return size_t(processes_.sum(uint64_t(snap_.particles.size()))); }


std::vector<MergeRecord> Simulation::merge_on_processes(std::vector<uint8_t>& drop) {
  ParticleStore& p = snap_.particles;
  const size_t ng = p.count(type_gas);
  const int me = processes_.rank(), R = processes_.size();
  const double box = gravity_.periodic_box();
  drop.assign(p.size(), 0);
  // Each process pairs its own gas that may merge, beside copies of the others' within 4h
  // of it (a candidate's neighbours, and the earlier candidates that could take one), so
  // that the pairs are one process's (merge_candidates): only such gas takes part, and
  // ties go by the order of one process's store (origin), which the candidates keep.
  std::vector<ParticleRecord> mine;
  const BesideView here{hydro_acc_, gravity_.long_range_acc(), gravity_.long_range_pot()};
  auto temperature = [&](double u) { return cooling_.temperature(u); };
  std::vector<double> reach_box{HUGE_VAL, HUGE_VAL, HUGE_VAL, -HUGE_VAL, -HUGE_VAL, -HUGE_VAL, 0.0};
  for (size_t i = 0; i < ng; ++i)
    if (may_merge(p, i, merging_, frame_, st_.gas_reference_mass, temperature)) {
      mine.push_back(record_of(p, here, i, origin_[i], step_begin(i), step_end_[i], me));
      for (int d = 0; d < 3; ++d) {
        reach_box[size_t(d)] = std::min(reach_box[size_t(d)], p.pos[i][d]);
        reach_box[size_t(3 + d)] = std::max(reach_box[size_t(3 + d)], p.pos[i][d]);
      }
      reach_box[6] = std::max(reach_box[6], 4 * p.smoothing_length[i]);
    }
  if (!processes_.any(!mine.empty())) return {};
  std::vector<uint64_t> copied_origins;  // this process's candidates that others hold, in origin order
  std::vector<std::vector<ParticleRecord>> copies =
      copies_within_reach(mine, processes_.all_gather(reach_box), me, box, copied_origins);
  std::vector<size_t> from;
  std::vector<ParticleRecord> all = processes_.all_to_all(copies, &from);
  copies.clear();
  // Own candidates and the copies, each run in origin order, into one origin order.
  from.insert(from.begin(), mine.size());
  all.insert(all.begin(), mine.begin(), mine.end());
  merge_runs(all, from, by_origin);
  ParticleStore c;
  Beside none;
  std::vector<int8_t> span;
  std::vector<int64_t> end;
  store_from(all, false, false, c, none, span, end, nullptr);
  const size_t n = c.size();
  std::vector<uint8_t> own(n);
  std::vector<uint64_t> origin(n);
  std::vector<double> h(n), support(n);
  for (size_t k = 0; k < n; ++k) {
    own[k] = all[k].process == me;
    origin[k] = all[k].origin;
    h[k] = c.smoothing_length[k];
    support[k] = CubicSplineKernel::support * h[k];
  }
  Octree tree;
  tree.set_period(box);
  if (n > 0) {  // a process without candidates still takes part in the rounds
    tree.build(c.pos, c.mass, std::vector<double>(n, 0.0));
    tree.set_sph_support(support, n);
  }
  // A round's updates of the candidates other processes hold (this process's that it copied
  // to them, and the copies it paired) go to every process, which takes those it holds.
  struct Update {
    uint64_t origin;
    uint8_t used;
  };
  const PairingRound round = [&](std::vector<PairingUpdate>& updates, bool undecided) {
    ++merge_rounds_;
    std::vector<Update> out;
    for (const PairingUpdate& u : updates)
      if (!own[u.candidate] ||
          std::binary_search(copied_origins.begin(), copied_origins.end(), origin[u.candidate]))
        out.push_back({origin[u.candidate], u.used});
    updates.clear();
    for (const Update& u : processes_.all_gather(out)) {
      const auto at = std::lower_bound(origin.begin(), origin.end(), u.origin);
      if (at != origin.end() && *at == u.origin) updates.push_back({uint32_t(at - origin.begin()), u.used});
    }
    return processes_.any(undecided);
  };
  std::vector<uint8_t> gone;
  std::vector<uint32_t> proposer;
  const std::vector<MergeRecord> made =
      merge_candidates(c, tree, own, merging_, frame_, st_.gas_reference_mass, round, gone, proposer);
  // The owners apply the pairs: the absorbed are dropped, the survivors take the merged state.
  std::vector<std::vector<ParticleRecord>> survivors(static_cast<size_t>(R));
  std::vector<std::vector<uint64_t>> absorbed(static_cast<size_t>(R));  // their origins
  for (size_t k = 0; k < n; ++k) {
    const ParticleRecord& r = all[k];
    if (gone[k])
      absorbed[size_t(r.process)].push_back(r.origin);
    else if (c.mass[k] != r.mass)  // a survivor, with its partner's mass
      survivors[size_t(r.process)].push_back(
          record_of(c, {none.hydro_acc, none.long_acc, none.long_pot}, k, r.origin, r.step_begin, r.step_end, r.process));
  }
  auto local = [&](uint64_t o) { return size_t(std::lower_bound(origin_.begin(), origin_.end(), o) - origin_.begin()); };
  for (uint64_t o : processes_.all_to_all(absorbed)) drop[local(o)] = 1;
  for (const ParticleRecord& r : processes_.all_to_all(survivors)) put_record(r, p, local(r.origin));
  return in_one_process_order(made, proposer, h, origin, processes_);
}

}  // namespace protogal
