#include "domain.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "morton.hpp"

namespace protogal {

uint64_t KeyCube::key(const Vec3& x) const {
  const double scale = double(uint64_t(1) << bits) / side;
  uint64_t cell[3];
  for (int d = 0; d < 3; ++d) {
    const double s = (x[d] - lo[d]) * scale;
    cell[d] = std::min<uint64_t>((uint64_t(1) << bits) - 1, uint64_t(std::max(0.0, s)));
  }
  return morton_key(cell);
}

KeyCube KeyCube::doubled() const {
  KeyCube c = *this;
  c.side = 2 * side;
  for (int d = 0; d < 3; ++d) c.lo[d] = centre[d] - side;
  return c;
}

KeyCube KeyCube::around(const std::vector<Vec3>& pos, double box, const ProcessGroup& processes) {
  KeyCube c;
  if (box > 0) {
    c.side = box;
    for (int d = 0; d < 3; ++d) c.centre[d] = 0.5 * box;
    return c;
  }
  std::vector<double> lo(3, HUGE_VAL), hi(3, -HUGE_VAL);
  for (const Vec3& x : pos)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], x[d]);
      hi[d] = std::max(hi[d], x[d]);
    }
  processes.min(lo);
  processes.max(hi);
  for (int d = 0; d < 3; ++d)
    if (!std::isfinite(lo[d])) lo[d] = hi[d] = 0;  // no particles anywhere
  Octree::bounding_cube(lo.data(), hi.data(), c.centre, c.side);
  for (int d = 0; d < 3; ++d) c.lo[d] = c.centre[d] - 0.5 * c.side;
  return c;
}

std::vector<uint32_t> curve_order(const ParticleStore& p, const KeyCube& cube) {
  const size_t n = p.size();
  if (n >= UINT32_MAX) throw std::invalid_argument("curve_order: too many particles");
  std::vector<uint64_t> keys(n);
  for (size_t i = 0; i < n; ++i) keys[i] = cube.key(p.pos[i]);
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    if (p.type[a] != p.type[b]) return p.type[a] < p.type[b];
    return keys[a] != keys[b] ? keys[a] < keys[b] : a < b;
  });
  return order;
}

void sort_along_curve(ParticleStore& p, const ProcessGroup& processes) {
  p.permute(curve_order(p, KeyCube::around(p.pos, 0, processes).doubled()));
}

Domain Domain::balanced(const KeyCube& cube, const std::vector<uint64_t>& keys, const std::vector<uint64_t>& weights,
                        const ProcessGroup& processes) {
  const size_t R = size_t(processes.size());
  Domain d;
  d.cube_ = cube;
  const uint64_t end = uint64_t(1) << (3 * KeyCube::bits);
  if (R == 1) {
    d.starts_ = {0, end};
    return d;
  }
  // Sorted keys and the running weight below each, so that the weight below any key is one search.
  std::vector<size_t> order(keys.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return keys[a] < keys[b]; });
  std::vector<uint64_t> sorted(keys.size()), below(keys.size() + 1, 0);
  for (size_t k = 0; k < order.size(); ++k) {
    sorted[k] = keys[order[k]];
    below[k + 1] = below[k] + weights[order[k]];
  }
  auto local_below = [&](uint64_t key) {
    return below[size_t(std::lower_bound(sorted.begin(), sorted.end(), key) - sorted.begin())];
  };
  const unsigned __int128 total = processes.sum(below.back());
  // Cut j is the smallest key with at least j/R of the weight below it.
  std::vector<uint64_t> lo(R - 1, 0), hi(R - 1, end);
  for (int bit = 0; bit <= 3 * KeyCube::bits; ++bit) {
    std::vector<uint64_t> mid(R - 1), w(R - 1);
    for (size_t j = 0; j + 1 < R; ++j) {
      mid[j] = lo[j] + (hi[j] - lo[j]) / 2;
      w[j] = local_below(mid[j]);
    }
    processes.sum(w);
    for (size_t j = 0; j + 1 < R; ++j) {
      if (lo[j] == hi[j]) continue;
      if ((unsigned __int128)w[j] * R >= total * (j + 1)) hi[j] = mid[j];
      else lo[j] = mid[j] + 1;
    }
  }
  d.starts_.assign(1, 0);
  for (size_t j = 0; j + 1 < R; ++j) d.starts_.push_back(lo[j]);
  d.starts_.push_back(end);
  return d;
}

Domain Domain::with_cuts(const KeyCube& cube, std::vector<uint64_t> starts) {
  const uint64_t end = uint64_t(1) << (3 * KeyCube::bits);
  if (starts.size() < 2 || starts.front() != 0 || starts.back() != end || !std::is_sorted(starts.begin(), starts.end()))
    throw std::invalid_argument("domain cuts must rise from 0 to 2^63");
  Domain d;
  d.cube_ = cube;
  d.starts_ = std::move(starts);
  return d;
}

int Domain::owner(uint64_t key) const {
  return int(std::upper_bound(starts_.begin() + 1, starts_.end() - 1, key) - starts_.begin()) - 1;
}

std::vector<size_t> places_by_destination(const std::vector<int>& dest, int processes, std::vector<size_t>& counts) {
  counts.assign(size_t(processes), 0);
  for (int d : dest) ++counts[size_t(d)];
  std::vector<size_t> at(size_t(processes), 0), place(dest.size());
  for (size_t r = 1; r < at.size(); ++r) at[r] = at[r - 1] + counts[r - 1];
  for (size_t i = 0; i < dest.size(); ++i) place[i] = at[size_t(dest[i])]++;
  return place;
}

}  // namespace protogal
