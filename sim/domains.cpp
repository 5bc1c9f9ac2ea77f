// The integrator on several processes (issue 15): each process evolves the particles of its
// domain (core/domain), gravity sums across the processes (Gravity::compute with the
// group), and what needs every particle at once (statistics, snapshots, checkpoints) runs
// on rank 0 with the whole state gathered in the order of one process. Collisionless
// isolated runs for now: gas (its neighbours across domains) and TreePM (the mesh across
// processes) are refused on more than one process.
#include <algorithm>
#include <numeric>

#include "domain.hpp"
#include "error.hpp"
#include "log.hpp"
#include "simulation.hpp"

namespace protogal {

namespace {

/// Everything the integrator keeps of a collisionless particle, for moving and gathering it.
struct ParticleRecord {
  uint64_t origin, id;
  double mass, pos[3], vel[3], acc[3], pot;
  int64_t step_begin, step_end;
  uint64_t work;    ///< gravity interactions since the domains were last cut
  int32_t process;  ///< the process that holds it
  uint8_t type, softening_class;
  int8_t time_bin;
};

ParticleRecord record_of(const ParticleStore& p, size_t i, uint64_t origin, int64_t begin, int64_t end,
                         int process, uint64_t work = 0) {
  ParticleRecord r{};
  r.work = work;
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

/// A store (no gas) and the step ticks from records sorted by origin.
void store_from(const std::vector<ParticleRecord>& recs, ParticleStore& p, std::vector<int64_t>& begin,
                std::vector<int64_t>& end, std::vector<uint64_t>* origin, std::vector<int32_t>* process = nullptr,
                std::vector<uint64_t>* work = nullptr) {
  p = ParticleStore{};
  p.resize(recs.size(), 0);
  begin.resize(recs.size());
  end.resize(recs.size());
  if (origin) origin->resize(recs.size());
  if (process) process->resize(recs.size());
  if (work) work->resize(recs.size());
  for (size_t i = 0; i < recs.size(); ++i) {
    const ParticleRecord& r = recs[i];
    p.id[i] = r.id;
    p.mass[i] = r.mass;
    p.pos[i] = Vec3(r.pos[0], r.pos[1], r.pos[2]);
    p.vel[i] = Vec3(r.vel[0], r.vel[1], r.vel[2]);
    p.acc[i] = Vec3(r.acc[0], r.acc[1], r.acc[2]);
    p.pot[i] = r.pot;
    p.type[i] = r.type;
    p.softening_class[i] = r.softening_class;
    p.time_bin[i] = r.time_bin;
    begin[i] = r.step_begin;
    end[i] = r.step_end;
    if (origin) (*origin)[i] = r.origin;
    if (process) (*process)[i] = r.process;
    if (work) (*work)[i] = r.work;
  }
}

bool by_origin(const ParticleRecord& a, const ParticleRecord& b) { return a.origin < b.origin; }

}  // namespace

void Simulation::keep_own_domain() {
  if (processes_.size() == 1) return;
  ParticleStore& p = snap_.particles;
  if (processes_.any(has_gas_))
    throw InputError("'" + params_.string("InitialConditions", "file") +
                     "' holds gas: SPH on several processes is not implemented yet (issue 15); run it as one process, "
                     "with OMP_NUM_THREADS threads");
  if (gravity_.periodic_box() > 0)
    throw InputError("'" + params_.string("InitialConditions", "file") +
                     "' is a periodic box: TreePM on several processes is not implemented yet (issue 15); run it as "
                     "one process, with OMP_NUM_THREADS threads");
  const size_t total = origin_.empty() ? p.size() : total_particles();
  if (total < size_t(processes_.size()))
    throw InputError(log::format("%zu particles cannot be shared by %d processes", total, processes_.size()));
  bool recorded = false;
  if (!origin_.empty()) {  // a share of the initial conditions on each process
    step_begin_.assign(p.size(), 0);
    step_end_.assign(p.size(), 0);
  } else {
    // The whole state of a checkpoint on every process. One of as many processes says who
    // held what, so that a resumed run takes the steps of an uninterrupted one; otherwise
    // each keeps every R-th particle, as if it had read a share, and they move below.
    recorded = resumed_owner_.size() == p.size() && resumed_processes_ == processes_.size() &&
               std::all_of(resumed_owner_.begin(), resumed_owner_.end(),
                           [&](int32_t r) { return r >= 0 && r < processes_.size(); });
    std::vector<ParticleRecord> mine;
    for (size_t i = 0; i < p.size(); ++i) {
      const int owner = recorded ? resumed_owner_[i] : int(i % size_t(processes_.size()));
      if (owner == processes_.rank())
        mine.push_back(record_of(p, i, i, step_begin_[i], step_end_[i], owner,
                                 recorded && resumed_work_.size() == p.size() ? resumed_work_[i] : 0));
    }
    store_from(mine, p, step_begin_, step_end_, &origin_, nullptr, &work_);
    resumed_owner_.clear();
    resumed_work_.clear();
  }
  if (!recorded) redistribute();
  if (processes_.any(p.size() == 0))
    throw InputError(log::format("%zu particles leave a process of %d without any", total_particles(),
                                 processes_.size()));
}

void Simulation::redistribute() {
  if (processes_.size() == 1) return;
  const ParticleStore& p = snap_.particles;
  work_.resize(p.size(), 0);
  const KeyCube cube = KeyCube::around(p.pos, 0, processes_);
  std::vector<uint64_t> keys(p.size()), weight(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    keys[i] = cube.key(p.pos[i]);
    weight[i] = 1 + work_[i];
  }
  const Domain domain = Domain::balanced(cube, keys, weight, processes_);
  std::vector<ParticleRecord> out(p.size());
  std::vector<int> dest(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    out[i] = record_of(p, i, origin_[i], step_begin_[i], step_end_[i], processes_.rank());
    dest[i] = domain.owner(keys[i]);
  }
  std::vector<size_t> from;
  std::vector<ParticleRecord> mine = send_to_owners(std::move(out), dest, processes_, &from);
  merge_runs(mine, from, by_origin);
  store_from(mine, snap_.particles, step_begin_, step_end_, &origin_);
  work_.assign(snap_.particles.size(), 0);  // the next cut weighs the work done from now on
  ++rebalances_;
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

void Simulation::on_whole_state(const std::function<void()>& f) {
  if (processes_.size() == 1) {
    f();
    return;
  }
  const ParticleStore& p = snap_.particles;
  work_.resize(p.size(), 0);
  std::vector<ParticleRecord> mine(p.size());
  for (size_t i = 0; i < p.size(); ++i)
    mine[i] = record_of(p, i, origin_[i], step_begin_[i], step_end_[i], processes_.rank(), work_[i]);
  std::vector<size_t> counts;
  std::vector<ParticleRecord> all = processes_.gather(mine, &counts);
  if (!processes_.is_root()) return;
  merge_runs(all, counts, by_origin);
  ParticleStore whole;
  std::vector<int64_t> begin, end;
  store_from(all, whole, begin, end, nullptr, &whole_owner_, &whole_work_);
  std::swap(whole, snap_.particles);
  std::swap(begin, step_begin_);
  std::swap(end, step_end_);
  f();
  std::swap(whole, snap_.particles);
  std::swap(begin, step_begin_);
  std::swap(end, step_end_);
  whole_owner_.clear();
  whole_work_.clear();
}

Vec3 Simulation::centre_of_mass() const {
  const ParticleStore& p = snap_.particles;
  if (processes_.size() == 1) return p.centre_of_mass();
  double sums[4];
  for (int c = 0; c < 4; ++c)
    sums[c] = processes_.in_rank_order(0.0, [&](double s) {
      for (size_t i = 0; i < p.size(); ++i) s += c < 3 ? p.mass[i] * p.pos[i][c] : p.mass[i];
      return s;
    });
  if (!(sums[3] > 0)) return Vec3::Zero();
  return Vec3(sums[0], sums[1], sums[2]) / sums[3];
}

size_t Simulation::total_particles() const { return size_t(processes_.sum(uint64_t(snap_.particles.size()))); }

}  // namespace protogal
