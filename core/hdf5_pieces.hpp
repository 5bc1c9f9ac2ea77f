// One HDF5 file written by several processes without parallel HDF5: rank 0 writes, and each
// dataset holds every process's rows one after another in rank order, brought to rank 0 one
// process at a time. Rank 0 therefore holds its own particles and one other process's rows of
// one dataset, never the whole set (snapshots and checkpoints on several processes).
#pragma once
#include <numeric>
#include <string>
#include <vector>

#include "hdf5_util.hpp"
#include "processes.hpp"

namespace protogal::h5 {

/// The (Σ rows, ncol) dataset `name` in `loc` of every process's `rows` × `ncol` values
/// `mine`; on one process, write_dataset. Every process calls it; only rank 0 has `loc` (and
/// gets the dataset, for its attributes).
template <class T>
Handle write_dataset_in_pieces(hid_t loc, const std::string& name, const T* mine, size_t rows, size_t ncol,
                               const ProcessGroup& processes) {
  const std::vector<uint64_t> all = processes.all_gather(std::vector<uint64_t>{rows});
  Handle ds;
  if (processes.is_root()) ds = create_dataset<T>(loc, name, size_t(std::accumulate(all.begin(), all.end(), uint64_t(0))), ncol);
  size_t first = 0;
  processes.to_root_in_turn(mine, rows * ncol, [&](int, const T* items, size_t n) {
    write_rows(ds.get(), items, first, n / ncol, ncol);
    first += n / ncol;
  });
  return ds;
}

}  // namespace protogal::h5
