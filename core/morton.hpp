// Morton (Z-order) keys: the tree's sort order and the domain decomposition's curve.
#pragma once
#include <cstdint>

namespace protogal {

/// Spreads the low 21 bits of v so that there are two zero bits between each.
inline uint64_t spread_bits(uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

/// The key of integer cell coordinates (up to 21 bits each), x in the highest bit of each triple.
inline uint64_t morton_key(const uint64_t cell[3]) {
  return spread_bits(cell[0]) << 2 | spread_bits(cell[1]) << 1 | spread_bits(cell[2]);
}

}  // namespace protogal
