// Tests of comm/comm.cpp in one process: the block split covers every index once, in
// order, with sizes that differ by at most one; the collectives are the identity.
#include "comm/comm.h"

#include <gtest/gtest.h>

namespace gear::comm {
namespace {

TEST(Comm, BlocksCoverEveryIndexOnceInOrder) {
  for (long long n : {1LL, 2LL, 7LL, 4096LL})
    for (int k = 1; k <= 9 && k <= n; ++k) {
      long long next = 0, lo = n, hi = 0;
      for (int r = 0; r < k; ++r) {
        long long first = -1, count = -1;
        block(n, r, k, &first, &count);
        EXPECT_EQ(first, next) << n << " " << k << " " << r;
        next += count;
        lo = std::min(lo, count);
        hi = std::max(hi, count);
      }
      EXPECT_EQ(next, n);
      EXPECT_LE(hi - lo, 1);
    }
}

TEST(Comm, OneProcessIsAJobOfOneRank) {
  EXPECT_EQ(rank(), 0);
  EXPECT_EQ(size(), 1);
  const auto all = allgather("abc");
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0], "abc");
  std::vector<double> v{1.5, -2};
  allreduce_sum(v);
  EXPECT_EQ(v, (std::vector<double>{1.5, -2}));
}

}  // namespace
}  // namespace gear::comm
