// The one assertion helper of the suite: relative comparison that prints the measured
// error and the tolerance, and fails on NaN. Streamable: EXPECT_REL_NEAR(a, b, tol) << "context".
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace protogal_test {

inline ::testing::AssertionResult rel_near(const char* expr, double actual, double expected, double tol) {
  const double err = std::fabs(actual - expected) / std::max(std::fabs(expected), 1e-300);
  if (std::isfinite(actual) && err <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << expr << " = " << actual << ", expected " << expected
                                       << ": relative error " << err << " > tolerance " << tol;
}

}  // namespace protogal_test

#define EXPECT_REL_NEAR(actual, expected, tol) \
  EXPECT_TRUE(::protogal_test::rel_near(#actual, (actual), (expected), (tol)))
