#include "processes.hpp"

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "clock.hpp"
#include "log.hpp"

#ifdef PROTOGAL_HAVE_MPI
#include <mpi.h>
#endif

namespace protogal {

namespace {

#ifdef PROTOGAL_HAVE_MPI
/// The launchers' own variables: OpenMPI's mpirun, PMIx (OpenMPI 5, Slurm) and MPICH's hydra.
bool started_by_launcher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

/// MPI counts are ints: items of `item_bytes` as one derived type keep large messages in range.
int checked_count(size_t n) {
  if (n > size_t(INT_MAX)) throw std::runtime_error("more than 2^31 items in one MPI message");
  return int(n);
}

struct ItemType {
  MPI_Datatype type;
  explicit ItemType(size_t bytes) {
    MPI_Type_contiguous(checked_count(bytes), MPI_BYTE, &type);
    MPI_Type_commit(&type);
  }
  ~ItemType() { MPI_Type_free(&type); }
};
#endif

}  // namespace

std::string pml_for_one_node(const std::function<const char*(const char*)>& lookup) {
  const char* local = lookup("OMPI_COMM_WORLD_LOCAL_SIZE");
  const char* all = lookup("OMPI_COMM_WORLD_SIZE");
  if (!local || !all || std::strcmp(local, all) != 0) return "";
  if (lookup("OMPI_MCA_pml") || lookup("OMPI_MCA_mtl")) return "";  // mpirun --mca and -x arrive as these
  return "^cm";
}

ProcessGroup::ProcessGroup(int& argc, char**& argv) {
#ifdef PROTOGAL_HAVE_MPI
  if (!started_by_launcher()) return;
  if (const std::string pml = pml_for_one_node([](const char* name) { return std::getenv(name); }); !pml.empty())
    setenv("OMPI_MCA_pml", pml.c_str(), 0);
  int provided = 0;
  // OpenMP threads inside each process; only the main thread calls MPI.
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  entered_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (rank_ != 0) log::cap_level(log::Level::error);
#else
  (void)argc;
  (void)argv;
#endif
}

ProcessGroup::~ProcessGroup() {
#ifdef PROTOGAL_HAVE_MPI
  if (entered_) MPI_Finalize();
#endif
}

#ifdef PROTOGAL_HAVE_MPI
#define PROTOGAL_REDUCE(v, type, op)                                                                          \
  if (entered_ && size_ > 1) {                                                                                \
    const ScopedTimer watch(communication_seconds_);                                                            \
    MPI_Allreduce(MPI_IN_PLACE, v.data(), checked_count(v.size()), type, op, MPI_COMM_WORLD);                 \
  }
#else
#define PROTOGAL_REDUCE(v, type, op) (void)v
#endif

void ProcessGroup::sum(std::vector<uint64_t>& v) const { PROTOGAL_REDUCE(v, MPI_UINT64_T, MPI_SUM); }
void ProcessGroup::min(std::vector<double>& v) const { PROTOGAL_REDUCE(v, MPI_DOUBLE, MPI_MIN); }
void ProcessGroup::max(std::vector<double>& v) const { PROTOGAL_REDUCE(v, MPI_DOUBLE, MPI_MAX); }
#undef PROTOGAL_REDUCE

uint64_t ProcessGroup::sum(uint64_t v) const {
  std::vector<uint64_t> w{v};
  sum(w);
  return w[0];
}

bool ProcessGroup::any(bool v) const { return sum(uint64_t(v)) > 0; }

int64_t ProcessGroup::min(int64_t v) const {
#ifdef PROTOGAL_HAVE_MPI
  if (entered_ && size_ > 1) {
    const ScopedTimer watch(communication_seconds_);
    MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT64_T, MPI_MIN, MPI_COMM_WORLD);
  }
#endif
  return v;
}

void ProcessGroup::sum_in_rank_order(std::vector<double>& v) const {
#ifdef PROTOGAL_HAVE_MPI
  if (!entered_ || size_ == 1) return;
  const ScopedTimer watch(communication_seconds_);
  const int n = checked_count(v.size());
  if (rank_ > 0) {
    std::vector<double> before(v.size());
    MPI_Recv(before.data(), n, MPI_DOUBLE, rank_ - 1, 8, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    for (size_t k = 0; k < v.size(); ++k) v[k] = before[k] + v[k];
  }
  if (rank_ + 1 < size_) MPI_Send(v.data(), n, MPI_DOUBLE, rank_ + 1, 8, MPI_COMM_WORLD);
  MPI_Bcast(v.data(), n, MPI_DOUBLE, size_ - 1, MPI_COMM_WORLD);
#else
  (void)v;
#endif
}

double ProcessGroup::receive_running(double start) const {
#ifdef PROTOGAL_HAVE_MPI
  if (entered_ && rank_ > 0) {
    const ScopedTimer watch(communication_seconds_);
    MPI_Recv(&start, 1, MPI_DOUBLE, rank_ - 1, 7, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  }
#endif
  return start;
}

double ProcessGroup::pass_running(double v) const {
#ifdef PROTOGAL_HAVE_MPI
  if (entered_ && size_ > 1) {
    const ScopedTimer watch(communication_seconds_);
    if (rank_ + 1 < size_) MPI_Send(&v, 1, MPI_DOUBLE, rank_ + 1, 7, MPI_COMM_WORLD);
    MPI_Bcast(&v, 1, MPI_DOUBLE, size_ - 1, MPI_COMM_WORLD);
  }
#endif
  return v;
}

void ProcessGroup::gather_bytes(const void* mine, size_t n_items, size_t item_bytes, std::vector<size_t>& counts,
                                bool to_all, const Receive& receive) const {
  counts.assign(size_t(size_), n_items);
#ifdef PROTOGAL_HAVE_MPI
  if (entered_ && size_ > 1) {
    const ScopedTimer watch(communication_seconds_);
    const ItemType item(item_bytes);
    const int n = checked_count(n_items);
    std::vector<int> all(static_cast<size_t>(size_)), displ(static_cast<size_t>(size_));
    MPI_Allgather(&n, 1, MPI_INT, all.data(), 1, MPI_INT, MPI_COMM_WORLD);
    size_t total = 0;
    for (int r = 0; r < size_; ++r) {
      displ[r] = checked_count(total);
      total += size_t(all[r]);
      counts[r] = size_t(all[r]);
    }
    if (to_all) {
      MPI_Allgatherv(mine, n, item.type, receive(total), all.data(), displ.data(), item.type, MPI_COMM_WORLD);
      return;
    }
    void* out = receive(rank_ == 0 ? total : 0);
    MPI_Gatherv(mine, n, item.type, out, all.data(), displ.data(), item.type, 0, MPI_COMM_WORLD);
    if (rank_ != 0) counts.assign(size_t(size_), 0);
    return;
  }
#else
  (void)to_all;
#endif
  void* out = receive(n_items);
  if (n_items > 0) std::memcpy(out, mine, n_items * item_bytes);
}

void ProcessGroup::to_root_bytes(const void* mine, size_t n_items, size_t item_bytes, std::vector<char>& buffer,
                                 const std::function<void(int rank, size_t items)>& receive) const {
#ifdef PROTOGAL_HAVE_MPI
  if (!entered_ || size_ == 1) return;
  const ItemType item(item_bytes);
  if (rank_ != 0) {
    const ScopedTimer watch(communication_seconds_);
    const uint64_t n = n_items;
    MPI_Send(&n, 1, MPI_UINT64_T, 0, 9, MPI_COMM_WORLD);
    MPI_Send(mine, checked_count(n_items), item.type, 0, 10, MPI_COMM_WORLD);
    return;
  }
  for (int r = 1; r < size_; ++r) {
    uint64_t n = 0;
    {  // the writing that `receive` does is not communication
      const ScopedTimer watch(communication_seconds_);
      MPI_Recv(&n, 1, MPI_UINT64_T, r, 9, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      buffer.resize(size_t(n) * item_bytes);
      MPI_Recv(buffer.data(), checked_count(size_t(n)), item.type, r, 10, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    }
    receive(r, size_t(n));
  }
#else
  (void)mine, (void)n_items, (void)item_bytes, (void)buffer, (void)receive;
#endif
}

void ProcessGroup::exchange_bytes(const void* send, const std::vector<size_t>& send_counts,
                                  std::vector<size_t>& recv_counts, size_t item_bytes, const Receive& receive) const {
#ifdef PROTOGAL_HAVE_MPI
  if (entered_ && size_ > 1) {
    const ScopedTimer watch(communication_seconds_);
    const ItemType item(item_bytes);
    std::vector<int> sc(static_cast<size_t>(size_)), rc(static_cast<size_t>(size_)), sd(static_cast<size_t>(size_)), rd(static_cast<size_t>(size_));
    size_t at = 0;
    for (int r = 0; r < size_; ++r) {
      sc[r] = checked_count(send_counts[r]);
      sd[r] = checked_count(at);
      at += send_counts[r];
    }
    MPI_Alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, MPI_COMM_WORLD);
    size_t total = 0;
    recv_counts.assign(size_t(size_), 0);
    for (int r = 0; r < size_; ++r) {
      rd[r] = checked_count(total);
      total += size_t(rc[r]);
      recv_counts[r] = size_t(rc[r]);
    }
    MPI_Alltoallv(send, sc.data(), sd.data(), item.type, receive(total), rc.data(), rd.data(), item.type,
                  MPI_COMM_WORLD);
    return;
  }
#endif
  recv_counts.assign(size_t(size_), 0);
  recv_counts[0] = send_counts.empty() ? 0 : send_counts[0];
  void* out = receive(recv_counts[0]);
  if (recv_counts[0] > 0) std::memcpy(out, send, recv_counts[0] * item_bytes);
}

int ProcessGroup::finish(int status, bool agreed) const {
#ifdef PROTOGAL_HAVE_MPI
  if (status != 0 && !agreed && entered_ && size_ > 1) {
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, status);
  }
#else
  (void)agreed;
#endif
  return status;
}

}  // namespace protogal
