// Block time steps: bin choice and alignment on the power-of-two hierarchy.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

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

// Every step the integrator opens or the limiter cuts is kept as its end and a byte: the
// beginning must come back exactly, and a pair that is no such step must be refused.
TEST(Timestep, AStepComesBackFromItsEndAndSpan) {
  size_t steps = 0;
  for (int bin = 0; bin <= kMaxBin; bin += 3)
    for (int64_t start = 0; start + bin_ticks(bin) <= bin_ticks(0); start += std::max(bin_ticks(bin), bin_ticks(0) / 5)) {
      const int64_t begin = start - start % bin_ticks(bin);  // a step opens on a multiple of its length
      const int64_t end = begin + bin_ticks(bin);
      EXPECT_EQ(step_begin_from(end, step_span(begin, end)), begin);
      ++steps;
      // The limiter cuts it at any tick inside to the next boundary of any shorter bin.
      for (int woken = bin + 1; woken <= kMaxBin; woken += 5)
        for (int64_t now = begin; now < end; now += std::max<int64_t>(1, bin_ticks(bin) / 7)) {
          const int64_t cut = next_boundary(woken, now);
          ASSERT_LE(cut, end);
          EXPECT_EQ(step_begin_from(cut, step_span(begin, cut)), begin) << bin << " " << woken << " " << now;
          ++steps;
        }
    }
  EXPECT_GT(steps, 1000u);
  EXPECT_EQ(step_span(7, 7), -1);
  EXPECT_EQ(step_begin_from(7, -1), 7);
  EXPECT_THROW(step_span(3, 5), std::logic_error);   // begins on no multiple of 2
  EXPECT_THROW(step_span(12, 20), std::logic_error); // 8 long, but 12 is no multiple of 8
  EXPECT_THROW(step_span(5, 4), std::logic_error);
  EXPECT_THROW(step_span(INT64_MIN, INT64_MAX), std::logic_error);  // a corrupt checkpoint's pair
  EXPECT_THROW(step_span(-8, 0), std::logic_error);
}

TEST(Timestep, AccelerationCriterion) {
  EXPECT_DOUBLE_EQ(acceleration_timestep(0.2, 0.01, 4.0), 0.2 * 0.05);
  EXPECT_TRUE(std::isinf(acceleration_timestep(0.2, 0.01, 0.0)));
}
