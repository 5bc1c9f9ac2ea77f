// Block time steps: bin choice and alignment on the power-of-two hierarchy.
#include <gtest/gtest.h>

#include <cmath>

#include "timestep/timestep.hpp"

using namespace protogal;

TEST(Timestep, BinIsLargestPowerOfTwoStepNotAboveWanted) {
  EXPECT_EQ(bin_for_step(1.0, 1.0), 0);
  EXPECT_EQ(bin_for_step(2.0, 1.0), 0);
  EXPECT_EQ(bin_for_step(0.5, 1.0), 1);
  EXPECT_EQ(bin_for_step(0.49, 1.0), 2);
  EXPECT_EQ(bin_for_step(0.26, 1.0), 2);
  EXPECT_EQ(bin_for_step(0.25, 1.0), 2);
  EXPECT_EQ(bin_for_step(1e-300, 1.0), kMaxBin);
  EXPECT_EQ(bin_for_step(0.0, 1.0), kMaxBin);
  for (double want = 1e-6; want < 1; want *= 1.37) {
    const int b = bin_for_step(want, 1.0);
    EXPECT_LE(std::ldexp(1.0, -b), want);
    EXPECT_GT(std::ldexp(1.0, -(b - 1)), want);
  }
}

TEST(Timestep, LongerStepsWaitForTheirBoundary) {
  const int64_t half = bin_ticks(1);
  EXPECT_EQ(aligned_bin(0, 0), 0);
  EXPECT_EQ(aligned_bin(0, half), 1);       // mid-way through a top step: half steps at most
  EXPECT_EQ(aligned_bin(0, half / 2), 2);
  EXPECT_EQ(aligned_bin(3, half), 3);       // shorter steps are always allowed
  EXPECT_EQ(aligned_bin(0, 3 * bin_ticks(5)), 5);
}

TEST(Timestep, AccelerationCriterion) {
  EXPECT_DOUBLE_EQ(acceleration_timestep(0.2, 0.01, 4.0), 0.2 * 0.05);
  EXPECT_TRUE(std::isinf(acceleration_timestep(0.2, 0.01, 0.0)));
}
