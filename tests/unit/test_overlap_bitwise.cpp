// The narrow phase against its previous implementation (overlap_reference.cpp): every result
// and every cache left behind must be the same to the bit (overlap_bitwise.h for the pairs).
// A hundred times as many pairs: tests/long/test_overlap_bitwise_long.cpp.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "tests/unit/overlap_bitwise.h"

namespace edwards::testing::bitwise {
namespace {

TEST(OverlapBitwise, SameBitsAsTheReference) {
  Counts counts;
  std::string failure;
  ASSERT_TRUE(compare_with_reference(20261214, 600000, counts, failure)) << failure;
  std::printf(
      "bitwise: %ld pairs, %ld calls: %ld light, %ld deep, %ld contained, %ld empty, %ld "
      "thrown\n",
      counts.configurations, counts.calls, counts.light, counts.deep, counts.contained,
      counts.empty, counts.thrown);
  EXPECT_GT(counts.light, counts.calls / 2);
  EXPECT_GT(counts.deep, 0);
  EXPECT_GT(counts.contained, 0);
  EXPECT_GT(counts.thrown, 0);
}

TEST(OverlapBitwise, SameBitsOnTheEdgeOfEveryDecision) {
  Counts counts;
  std::string failure;
  ASSERT_TRUE(compare_on_boundaries(20261215, 40000, counts, failure)) << failure;
  std::printf("boundaries: %ld pairs of neighbours, %ld calls: %ld light, %ld empty\n",
              counts.configurations, counts.calls, counts.light, counts.empty);
  EXPECT_GT(counts.configurations, 20000);
}

}  // namespace
}  // namespace edwards::testing::bitwise
