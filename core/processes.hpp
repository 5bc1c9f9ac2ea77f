// The processes of a run: one, or the R that mpirun started (issue 15). MPI is entered only
// when a launcher started this process, so every tool run on its own behaves as in a build
// without MPI. Built with MPI when CMake finds it (-DPROTOGAL_MPI=OFF builds without).
//
// The collectives below are the only place the project calls MPI. With one process they
// copy locally, so code written for R processes is the code that runs on one. Reductions of
// floating-point numbers go through `in_rank_order`, so their bits depend on R at most, never
// on timing; integer reductions are exact.
#pragma once
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

namespace protogal {

/// The PML that OpenMPI is told to choose from before MPI_Init, given the environment
/// (`lookup` returns a variable's value or nullptr): "^cm" where OpenMPI's launcher started
/// every process on one node and the user chose neither a PML nor an MTL, otherwise "" (its
/// own choice stands). A run on one node uses no network, and the cm PML spends 0.2 s of
/// each start probing libfabric, PSM and PSM2 for one (docs/scaling.md); without cm OpenMPI
/// still takes UCX where UCX works, else ob1 with shared memory.
std::string pml_for_one_node(const std::function<const char*(const char*)>& lookup);

class ProcessGroup {
 public:
  /// One process, without MPI (tests, and code that is handed no group).
  ProcessGroup() = default;
  /// Enters MPI when a launcher (mpirun, srun) started this process.
  ProcessGroup(int& argc, char**& argv);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }

  /// Element-wise sums, minima and maxima over all processes (exact for integers).
  void sum(std::vector<uint64_t>& v) const;
  uint64_t sum(uint64_t v) const;
  void min(std::vector<double>& v) const;
  void max(std::vector<double>& v) const;
  bool any(bool v) const;
  int64_t min(int64_t v) const;
  /// Every process's `mine`, concatenated in rank order (the same on every process).
  template <class T>
  std::vector<T> all_gather(const std::vector<T>& mine, std::vector<size_t>* counts = nullptr) const;
  /// Every process's `mine`, concatenated in rank order, on rank 0 (empty elsewhere).
  template <class T>
  std::vector<T> gather(const std::vector<T>& mine, std::vector<size_t>* counts = nullptr) const;
  /// send[r] goes to process r; returns what arrived, concatenated by source rank, with
  /// the number from each source in `counts`.
  template <class T>
  std::vector<T> all_to_all(const std::vector<std::vector<T>>& send, std::vector<size_t>* counts = nullptr) const;
  /// The same from one list ordered by destination, send_counts[r] items for process r (no
  /// packed copy of it is made).
  template <class T>
  std::vector<T> all_to_all(const std::vector<T>& by_destination, const std::vector<size_t>& send_counts,
                            std::vector<size_t>* counts = nullptr) const;
  /// Every process's `mine` brought to rank 0 one process at a time, in rank order: rank 0
  /// calls `take(rank, items, n)` for each process, its own first, while the later ones wait
  /// to send; so it holds one other process's items at a time (checkpoints in pieces).
  template <class T, class Take>
  void to_root_in_turn(const T* mine, size_t n, Take&& take) const;
  /// Element-wise sums formed in rank order, ((v_0 + v_1) + v_2) + ..., so their bits depend
  /// on R only; every process gets them. The vectors pass through the processes in turn
  /// (R - 1 messages one after another): for meshes of a few million cells.
  void sum_in_rank_order(std::vector<double>& v) const;
  /// A running value passed from rank 0 to R-1, each process applying `mine` to it in turn
  /// (so a sum is formed in the order of a one-process loop); every process gets the end value.
  template <class F>
  double in_rank_order(double start, F&& mine) const;
  /// A program's exit status: with several processes a failure on one stops them all (the
  /// others may be waiting for it in a collective), after the message it printed; unless
  /// `agreed`, a status every process reached together.
  int finish(int status, bool agreed = false) const;
  /// Wall-clock seconds this process has spent so far inside the calls above that pass
  /// messages (several processes): the transfers and the waiting for the other processes,
  /// which is what a split of the work costs beyond the work itself. FFTW's MPI transforms
  /// (physics/pm) are not counted.
  double communication_seconds() const { return communication_seconds_; }

 private:
  /// Where arriving items go: called once with their number, returns storage for them (so
  /// they land in the caller's vector, not in a copy first).
  using Receive = std::function<void*(size_t items)>;
  /// Rank 0: `receive` is called for each other process in rank order, with what it sent
  /// stored in `buffer`; the others send `mine`.
  void to_root_bytes(const void* mine, size_t n_items, size_t item_bytes, std::vector<char>& buffer,
                     const std::function<void(int rank, size_t items)>& receive) const;
  void exchange_bytes(const void* send, const std::vector<size_t>& send_counts, std::vector<size_t>& recv_counts,
                      size_t item_bytes, const Receive& receive) const;
  void gather_bytes(const void* mine, size_t n_items, size_t item_bytes, std::vector<size_t>& counts, bool to_all,
                    const Receive& receive) const;
  template <class T>
  std::vector<T> gather_items(const std::vector<T>& mine, std::vector<size_t>* counts, bool to_all) const;
  double receive_running(double start) const;
  double pass_running(double v) const;  ///< sends v on; returns the last rank's value

  bool entered_ = false;
  int rank_ = 0, size_ = 1;
  mutable double communication_seconds_ = 0;
};

template <class T>
std::vector<T> ProcessGroup::all_gather(const std::vector<T>& mine, std::vector<size_t>* counts) const {
  return gather_items(mine, counts, true);
}

template <class T>
std::vector<T> ProcessGroup::gather(const std::vector<T>& mine, std::vector<size_t>* counts) const {
  return gather_items(mine, counts, false);
}

template <class T>
std::vector<T> ProcessGroup::gather_items(const std::vector<T>& mine, std::vector<size_t>* counts, bool to_all) const {
  static_assert(std::is_trivially_copyable_v<T>, "sent as bytes");
  std::vector<size_t> n;
  std::vector<T> out;
  gather_bytes(mine.data(), mine.size(), sizeof(T), n, to_all, [&](size_t items) -> void* {
    out.resize(items);
    return out.data();
  });
  if (counts) *counts = std::move(n);
  return out;
}

template <class T>
std::vector<T> ProcessGroup::all_to_all(const std::vector<std::vector<T>>& send, std::vector<size_t>* counts) const {
  std::vector<size_t> send_counts(size_t(size_), 0);
  std::vector<T> packed;
  size_t total = 0;
  for (const auto& items : send) total += items.size();
  packed.reserve(total);
  for (int r = 0; r < size_ && r < int(send.size()); ++r) {
    send_counts[r] = send[r].size();
    packed.insert(packed.end(), send[r].begin(), send[r].end());
  }
  return all_to_all(packed, send_counts, counts);
}

template <class T>
std::vector<T> ProcessGroup::all_to_all(const std::vector<T>& by_destination, const std::vector<size_t>& send_counts,
                                        std::vector<size_t>* counts) const {
  static_assert(std::is_trivially_copyable_v<T>, "sent as bytes");
  std::vector<size_t> recv_counts;
  std::vector<T> out;
  exchange_bytes(by_destination.data(), send_counts, recv_counts, sizeof(T), [&](size_t items) -> void* {
    out.resize(items);
    return out.data();
  });
  if (counts) *counts = std::move(recv_counts);
  return out;
}

template <class T, class Take>
void ProcessGroup::to_root_in_turn(const T* mine, size_t n, Take&& take) const {
  static_assert(std::is_trivially_copyable_v<T>, "sent as bytes");
  if (is_root()) take(0, mine, n);
  std::vector<char> buffer;
  to_root_bytes(mine, n, sizeof(T), buffer, [&](int rank, size_t items) {
    take(rank, reinterpret_cast<const T*>(buffer.data()), items);
  });
}

template <class F>
double ProcessGroup::in_rank_order(double start, F&& mine) const {
  const double v = receive_running(start);
  return pass_running(mine(v));
}

}  // namespace protogal
