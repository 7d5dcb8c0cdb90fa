#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "engine/geometry/polygon.h"

namespace edwards {
namespace {

constexpr double kPi = std::numbers::pi;

std::vector<Vec2> moved(std::vector<Vec2> poly, Vec2 offset) {
  for (Vec2& v : poly) v += offset;
  return poly;
}

TEST(RegularPolygon, VertexZeroOnPositiveXAxisAndCounterClockwise) {
  const std::vector<Vec2> deca = regular_polygon(10, 0.009);
  ASSERT_EQ(deca.size(), 10u);
  EXPECT_DOUBLE_EQ(deca[0].x, 0.009);
  EXPECT_DOUBLE_EQ(deca[0].y, 0.0);
  for (const Vec2 v : deca) EXPECT_NEAR(length(v), 0.009, 1e-17);  // a few ulp of 0.009
  EXPECT_GT(deca[1].y, 0.0);                                       // counter-clockwise
  EXPECT_TRUE(is_convex_ccw(deca));
}

TEST(RegularPolygon, RejectsBadArguments) {
  EXPECT_THROW(regular_polygon(2, 1.0), std::invalid_argument);
  EXPECT_THROW(regular_polygon(-5, 1.0), std::invalid_argument);
  EXPECT_THROW(regular_polygon(5, 0.0), std::invalid_argument);
  EXPECT_THROW(regular_polygon(5, -1.0), std::invalid_argument);
  EXPECT_THROW(regular_polygon(5, std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(regular_polygon(5, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(regular_polygon_inertia(2, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(regular_polygon_inertia(5, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(regular_polygon_inertia(5, 1.0, -1.0), std::invalid_argument);
}

TEST(PolygonArea, RegularPolygonMatchesClosedForm) {
  for (int n = 3; n <= 64; ++n) {
    const double r = 0.0063;
    const double expected = 0.5 * n * r * r * std::sin(2 * kPi / n);
    // A few roundings per vertex: relative 1e-14 is well above them and far below any slip.
    EXPECT_NEAR(polygon_area(regular_polygon(n, r)), expected, 1e-14 * expected) << n;
  }
}

TEST(PolygonArea, SignFollowsOrientation) {
  std::vector<Vec2> square{{0, 0}, {2, 0}, {2, 1}, {0, 1}};
  EXPECT_DOUBLE_EQ(polygon_area(square), 2.0);
  std::vector<Vec2> reversed(square.rbegin(), square.rend());
  EXPECT_DOUBLE_EQ(polygon_area(reversed), -2.0);
}

TEST(PolygonArea, SmallPolygonFarFromOriginKeepsItsDigits) {
  const double r = 0.009;
  const double expected = polygon_area(regular_polygon(10, r));
  const std::vector<Vec2> far = moved(regular_polygon(10, r), {1.0e4, -3.0e4});
  // Taking differences to vertex 0 first leaves only the rounding of the moved coordinates:
  // about eps * 3e4 m = 7e-12 m per coordinate, i.e. 1e-9 relative for r = 9 mm. The naive
  // shoelace about the world origin would lose everything (terms of 1e4 * 3e4 m^2).
  EXPECT_NEAR(polygon_area(far), expected, 1e-8 * expected);
}

TEST(PolygonCentroid, RegularPolygonCentredAtItsCentre) {
  const Vec2 c = polygon_centroid(moved(regular_polygon(7, 0.5), {3.0, -2.0}));
  EXPECT_NEAR(c.x, 3.0, 1e-15);
  EXPECT_NEAR(c.y, -2.0, 1e-15);
}

TEST(PolygonCentroid, TriangleIsVertexMean) {
  const std::vector<Vec2> t{{0, 0}, {3, 0}, {0, 6}};
  const Vec2 c = polygon_centroid(t);
  EXPECT_DOUBLE_EQ(c.x, 1.0);
  EXPECT_DOUBLE_EQ(c.y, 2.0);
}

TEST(PolygonCentroid, RejectsDegeneratePolygons) {
  const std::vector<Vec2> two{{0, 0}, {1, 0}};
  EXPECT_THROW(polygon_centroid(two), std::invalid_argument);
  const std::vector<Vec2> flat{{0, 0}, {1, 0}, {2, 0}};
  EXPECT_THROW(polygon_centroid(flat), std::invalid_argument);
}

TEST(PolygonInertia, RectangleMatchesClosedForm) {
  const double a = 0.05;
  const double b = 2.0;
  const double density = 7.0;
  const std::vector<Vec2> rect = moved({{0, 0}, {a, 0}, {a, b}, {0, b}}, {10.0, 4.0});
  const double mass = density * a * b;
  const double expected = mass * (a * a + b * b) / 12.0;
  EXPECT_NEAR(polygon_inertia(rect, density), expected, 1e-13 * expected);
}

TEST(PolygonInertia, GeneralFormulaAgreesWithRegularFormula) {
  for (int n = 3; n <= 16; ++n) {
    const double r = 0.009;
    const double density = 2.5;
    const std::vector<Vec2> poly = moved(regular_polygon(n, r), {0.3, 0.1});
    const double mass = density * polygon_area(poly);
    const double expected = regular_polygon_inertia(n, r, mass);
    EXPECT_NEAR(polygon_inertia(poly, density), expected, 1e-12 * expected) << n;
  }
}

TEST(PolygonInertia, RegularFormulaTendsToDisc) {
  // Large n: J -> m R^2 / 2.
  EXPECT_NEAR(regular_polygon_inertia(100000, 1.0, 1.0), 0.5, 1e-9);
  // Square of circumradius R: side a = R sqrt(2), J = m a^2 / 6 = m R^2 / 3.
  EXPECT_NEAR(regular_polygon_inertia(4, 1.0, 3.0), 1.0, 1e-15);
}

TEST(PolygonInertia, PositiveForClockwiseVertices) {
  std::vector<Vec2> square{{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  EXPECT_NEAR(polygon_inertia(square, 1.0), 1.0 / 6.0, 1e-15);
}

TEST(IsConvexCcw, AcceptsConvexRejectsTheRest) {
  EXPECT_TRUE(is_convex_ccw(std::vector<Vec2>{{0, 0}, {1, 0}, {0, 1}}));
  EXPECT_FALSE(is_convex_ccw(std::vector<Vec2>{{0, 0}, {0, 1}, {1, 0}}));          // clockwise
  EXPECT_FALSE(is_convex_ccw(std::vector<Vec2>{{0, 0}, {1, 0}, {2, 0}, {0, 1}}));  // collinear
  EXPECT_FALSE(is_convex_ccw(std::vector<Vec2>{{0, 0}, {1, 0}, {1, 0}, {0, 1}}));  // repeated
  EXPECT_FALSE(
      is_convex_ccw(std::vector<Vec2>{{0, 0}, {2, 0}, {1, 0.5}, {2, 2}, {0, 2}}));  // concave
  EXPECT_FALSE(is_convex_ccw(std::vector<Vec2>{{0, 0}, {1, 0}}));
  // A pentagram turns left at every vertex but winds twice.
  std::vector<Vec2> star;
  for (int k = 0; k < 5; ++k) {
    star.push_back({std::cos(4 * kPi * k / 5), std::sin(4 * kPi * k / 5)});
  }
  EXPECT_FALSE(is_convex_ccw(star));
  EXPECT_FALSE(is_convex_ccw(
      std::vector<Vec2>{{0, 0}, {1, 0}, {std::numeric_limits<double>::quiet_NaN(), 1}}));
}

// The vertex update in lanes must give exactly the scalar centre + rotate(v, c, s): every
// stored tap series depends on these bits.
TEST(PlacePolygon, SameBitsAsTheScalarRotation) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  std::uniform_real_distribution<double> angle(-100.0, 100.0);
  for (int trial = 0; trial < 20000; ++trial) {
    std::vector<Vec2> local = regular_polygon(3 + trial % 12, 0.001 + 0.01 * (trial % 7));
    const Vec2 centre{coordinate(random), coordinate(random)};
    const double a = angle(random);
    const double c = std::cos(a);
    const double s = std::sin(a);
    std::vector<Vec2> out(local.size());
    place_polygon(local.data(), static_cast<std::uint32_t>(local.size()), centre, c, s, out.data());
    for (std::size_t k = 0; k < local.size(); ++k) {
      const Vec2 expected = centre + rotate(local[k], c, s);
      ASSERT_EQ(std::bit_cast<std::uint64_t>(out[k].x), std::bit_cast<std::uint64_t>(expected.x));
      ASSERT_EQ(std::bit_cast<std::uint64_t>(out[k].y), std::bit_cast<std::uint64_t>(expected.y));
    }
  }
}

}  // namespace
}  // namespace edwards
