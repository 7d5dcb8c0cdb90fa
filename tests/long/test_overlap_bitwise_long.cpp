// Long: tests/unit/test_overlap_bitwise.cpp with a hundred times as many pairs and other seeds
// (~10 min). Run with `ctest -L long`.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "tests/unit/overlap_bitwise.h"

namespace edwards::testing::bitwise {
namespace {

TEST(OverlapBitwiseLong, SameBitsAsTheReference) {
  Counts counts;
  std::string failure;
  ASSERT_TRUE(compare_with_reference(7001, 60000000, counts, failure)) << failure;
  std::printf(
      "bitwise: %ld pairs, %ld calls: %ld light, %ld deep, %ld contained, %ld empty, %ld "
      "thrown\n",
      counts.configurations, counts.calls, counts.light, counts.deep, counts.contained,
      counts.empty, counts.thrown);
}

TEST(OverlapBitwiseLong, SameBitsOnTheEdgeOfEveryDecision) {
  Counts counts;
  std::string failure;
  ASSERT_TRUE(compare_on_boundaries(7002, 4000000, counts, failure)) << failure;
  std::printf("boundaries: %ld pairs of neighbours, %ld calls: %ld light, %ld empty\n",
              counts.configurations, counts.calls, counts.light, counts.empty);
}

}  // namespace
}  // namespace edwards::testing::bitwise
