// Tests metrics/wilson.cpp against published values (Newcombe 1998, Table I, method 3).
#include "metrics/wilson.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace gear::metrics {
namespace {

TEST(Wilson, NewcombeExamples) {
  struct Case {
    long long k, n;
    double lo, hi;
  };
  // four-decimal values as printed in the paper
  for (const Case& c : {Case{81, 263, 0.2553, 0.3662}, Case{15, 148, 0.0624, 0.1605},
                        Case{0, 20, 0.0, 0.1611}, Case{1, 29, 0.0061, 0.1718}}) {
    const Interval ci = wilson_interval(c.k, c.n);
    EXPECT_NEAR(ci.lo, c.lo, 5e-5) << c.k << "/" << c.n;
    EXPECT_NEAR(ci.hi, c.hi, 5e-5) << c.k << "/" << c.n;
  }
}

TEST(Wilson, SymmetricAndBounded) {
  const Interval half = wilson_interval(5, 10);
  EXPECT_NEAR(half.lo, 0.2366, 5e-5);
  EXPECT_NEAR(half.hi, 0.7634, 5e-5);
  EXPECT_NEAR(half.lo + half.hi, 1.0, 1e-12);
  const Interval all = wilson_interval(10, 10);
  EXPECT_NEAR(all.lo, 0.7225, 5e-5);
  EXPECT_DOUBLE_EQ(all.hi, 1.0);
  const Interval none = wilson_interval(0, 4096);
  EXPECT_DOUBLE_EQ(none.lo, 0.0);
  EXPECT_GT(none.hi, 0.0);
  EXPECT_LT(none.hi, 1e-3);
  // exact ends for every n: a 0-of-n baseline's floor must be matchable by 0 of n
  for (long long n : {1, 7, 25, 64, 100, 999}) {
    EXPECT_EQ(wilson_interval(0, n).lo, 0.0) << n;
    EXPECT_EQ(wilson_interval(n, n).hi, 1.0) << n;
  }
}

TEST(Wilson, NarrowsWithTrials) {
  const Interval small = wilson_interval(9, 10), big = wilson_interval(900, 1000);
  EXPECT_LT(big.hi - big.lo, small.hi - small.lo);
  EXPECT_LT(big.lo, 0.9);
  EXPECT_GT(big.hi, 0.9);
}

TEST(Wilson, NoTrialsIsUninformative) {
  const Interval ci = wilson_interval(0, 0);
  EXPECT_EQ(ci.lo, 0.0);
  EXPECT_EQ(ci.hi, 1.0);
}

TEST(Wilson, RejectsImpossibleCounts) {
  EXPECT_THROW(wilson_interval(11, 10), std::invalid_argument);
  EXPECT_THROW(wilson_interval(-1, 10), std::invalid_argument);
  EXPECT_THROW(wilson_interval(1, 10, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace gear::metrics
