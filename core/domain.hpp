// Domain decomposition (issue 15): the key line of a Morton curve over the whole volume, cut
// into one contiguous run per process so that each holds an equal share of the work. The
// cuts are found by bisection on the key itself, with one sum over the processes per bit,
// so they depend on the particles and their weights only, never on which process read
// which particle. protogal-fof uses it; the simulator's decomposition is to be the same.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "octree.hpp"
#include "particles.hpp"
#include "processes.hpp"

namespace protogal {

/// The cube the keys are measured in: the periodic box, or the cube the octree would build
/// around every process's particles (so that the domains' edges follow the tree's cells).
struct KeyCube {
  static constexpr int bits = 21;  ///< per dimension: 63-bit keys
  double lo[3] = {0, 0, 0};
  double centre[3] = {0.5, 0.5, 0.5};
  double side = 1;
  /// The key of a position (clamped into the cube).
  uint64_t key(const Vec3& x) const;
  /// The same centre and twice the side. Its cells below the top level are this cube's
  /// (the tree's cells on one process, so the same walks), and particles may move half a
  /// side out of this cube before they leave it.
  KeyCube doubled() const;
  /// `box` > 0: [0, box)^3; else the cube around all processes' `pos`.
  static KeyCube around(const std::vector<Vec3>& pos, double box, const ProcessGroup& processes);
};

/// The store's particles in the order of `cube`'s curve within each type (gas first), ties
/// by their present place: the permutation for ParticleStore::permute. The tree reads
/// positions and masses from the store through its own order, so a store in curve order
/// gives its walks nearby memory for nearby particles, as GADGET-4 keeps its particles along
/// its Peano-Hilbert curve.
std::vector<uint32_t> curve_order(const ParticleStore& p, const KeyCube& cube);
/// The store permuted into curve_order in the cube that the simulator cuts its domains in,
/// around every process's particles: how protogal-sim holds its particles from the start.
void sort_along_curve(ParticleStore& p, const ProcessGroup& processes);

/// An axis-aligned box, [lo, hi] in every dimension.
struct Box {
  double lo[3], hi[3];
};

class Domain {
 public:
  /// Cuts the key line so that every process's summed weight is as equal as whole keys
  /// allow (particles of one key stay together). `keys` and `weights` are this process's.
  static Domain balanced(const KeyCube& cube, const std::vector<uint64_t>& keys, const std::vector<uint64_t>& weights,
                         const ProcessGroup& processes);
  /// A cut made before (`starts` as `starts()` gave them, for `cube`), e.g. read from a
  /// checkpoint; throws std::invalid_argument unless they are a cut of the whole key line.
  static Domain with_cuts(const KeyCube& cube, std::vector<uint64_t> starts);
  /// The process that owns a key.
  int owner(uint64_t key) const;
  /// Process r owns the keys in [first_key(r), first_key(r + 1)).
  uint64_t first_key(int r) const { return starts_[size_t(r)]; }
  int processes() const { return int(starts_.size()) - 1; }
  const KeyCube& cube() const { return cube_; }
  const std::vector<uint64_t>& starts() const { return starts_; }

 private:
  KeyCube cube_;
  std::vector<uint64_t> starts_;  ///< R + 1 entries, 0 first and 2^63 last
};

/// Each item's place in a list ordered by destination process, `dest[i]` for item i (a
/// counting sort, keeping the order within each destination); `counts` gets the number for
/// each of the `processes`.
std::vector<size_t> places_by_destination(const std::vector<int>& dest, int processes, std::vector<size_t>& counts);

/// Each entry of `items` goes to process `dest[i]`; returns what this process receives,
/// concatenated by source rank (how many from each in `from`), keeping each source's order.
template <class T>
std::vector<T> send_to_owners(std::vector<T> items, const std::vector<int>& dest, const ProcessGroup& processes,
                              std::vector<size_t>* from = nullptr) {
  if (processes.size() == 1) {
    if (from) *from = {items.size()};
    return items;
  }
  // Ordered by destination, so that the items are held twice at most: a record of every
  // particle is the largest array then. Items in that order already (one destination, as
  // on two processes) are sent as they are.
  std::vector<size_t> counts;
  if (std::is_sorted(dest.begin(), dest.end())) {
    counts.assign(size_t(processes.size()), 0);
    for (int d : dest) ++counts[size_t(d)];
    return processes.all_to_all(items, counts, from);
  }
  const std::vector<size_t> place = places_by_destination(dest, processes.size(), counts);
  std::vector<T> by_destination(items.size());
  for (size_t i = 0; i < items.size(); ++i) by_destination[place[i]] = items[i];
  std::vector<T>().swap(items);  // (`items = {}` would keep its capacity)
  return processes.all_to_all(by_destination, counts, from);
}

/// One sorted list from runs that arrived sorted (`counts` long each, in order).
template <class T, class Less>
void merge_runs(std::vector<T>& v, const std::vector<size_t>& counts, Less less) {
  std::vector<size_t> bounds{0};
  for (size_t c : counts) bounds.push_back(bounds.back() + c);
  while (bounds.size() > 2) {  // merge neighbours pairwise: log2(runs) passes
    std::vector<size_t> next{0};
    for (size_t r = 0; r + 1 < bounds.size(); r += 2) {
      const size_t end = r + 2 < bounds.size() ? bounds[r + 2] : bounds[r + 1];
      if (r + 2 < bounds.size())
        std::inplace_merge(v.begin() + long(bounds[r]), v.begin() + long(bounds[r + 1]), v.begin() + long(end), less);
      next.push_back(end);
    }
    bounds = std::move(next);
  }
}

}  // namespace protogal
