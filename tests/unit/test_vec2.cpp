#include <gtest/gtest.h>

#include <numbers>

#include "engine/geometry/vec2.h"

namespace edwards {
namespace {

TEST(Vec2, CrossIsSignedParallelogramArea) {
  EXPECT_DOUBLE_EQ(cross({1, 0}, {0, 1}), 1.0);
  EXPECT_DOUBLE_EQ(cross({0, 1}, {1, 0}), -1.0);
  EXPECT_DOUBLE_EQ(cross({2, 3}, {4, 6}), 0.0);
}

TEST(Vec2, PerpRotatesCounterClockwise) {
  const Vec2 p = perp({1, 0});
  EXPECT_DOUBLE_EQ(p.x, 0.0);
  EXPECT_DOUBLE_EQ(p.y, 1.0);
}

TEST(Vec2, RotateByQuarterTurnMatchesPerp) {
  const double a = std::numbers::pi / 2;
  const Vec2 r = rotate({0.3, -0.7}, std::cos(a), std::sin(a));
  const Vec2 p = perp({0.3, -0.7});
  EXPECT_NEAR(r.x, p.x, 1e-15);
  EXPECT_NEAR(r.y, p.y, 1e-15);
  EXPECT_NEAR(length(r), length(Vec2{0.3, -0.7}), 1e-15);
}

}  // namespace
}  // namespace edwards
