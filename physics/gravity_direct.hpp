// Gravity by direct O(N^2) summation with the spline softening of the tree code: the
// reference the tree is tested against, and what small systems use (the spin of the
// initial conditions, ics/spin).
#pragma once
#include <cstdint>
#include <vector>

#include "particles.hpp"

namespace protogal {

/// Accelerations and potentials of the listed targets from all pairs, in double precision;
/// `support` is each particle's spline support (2.8 eps), a pair using the larger.
void gravity_direct(const std::vector<Vec3>& pos, const std::vector<double>& mass,
                    const std::vector<double>& support, double G,
                    const std::vector<uint32_t>& targets, std::vector<Vec3>& acc,
                    std::vector<double>& pot);

}  // namespace protogal
