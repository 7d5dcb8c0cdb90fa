#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "engine/geometry/box_clip.h"
#include "engine/geometry/polygon.h"
#include "tests/unit/boost_reference.h"

namespace edwards {
namespace {

using Poly = std::vector<Vec2>;

TEST(AreaInsideBox, HandCases) {
  const Poly square{{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  EXPECT_DOUBLE_EQ(area_inside_box(square, {1, 1}, {3, 3}), 1.0);        // corner quarter
  EXPECT_DOUBLE_EQ(area_inside_box(square, {-1, -1}, {3, 3}), 4.0);      // wholly inside
  EXPECT_DOUBLE_EQ(area_inside_box(square, {0.5, 0.5}, {1.5, 1}), 0.5);  // box inside polygon
  EXPECT_DOUBLE_EQ(area_inside_box(square, {3, 0}, {4, 2}), 0.0);        // apart
  EXPECT_DOUBLE_EQ(area_inside_box(square, {2, 0}, {4, 2}), 0.0);        // touching edge
  // Triangle (0,0),(2,0),(0,2) left of x = 1: its area 2 less the corner triangle 1/2.
  const Poly triangle{{0, 0}, {2, 0}, {0, 2}};
  EXPECT_DOUBLE_EQ(area_inside_box(triangle, {-5, -5}, {1, 5}), 1.5);
  // Decagon in a box cutting off exactly half: symmetric about the x axis.
  const Poly deca = regular_polygon(10, 0.009);
  EXPECT_NEAR(area_inside_box(deca, {-1, 0}, {1, 1}), 0.5 * polygon_area(deca), 1e-20);
}

TEST(AreaInsideBox, SmallGrainFarFromOrigin) {
  Poly deca = regular_polygon(10, 0.009);
  for (Vec2& v : deca) v += Vec2{1.0e3, -2.0e3};
  // Half of it lies above y = -2000.
  const double half = 0.5 * polygon_area(regular_polygon(10, 0.009));
  EXPECT_NEAR(area_inside_box(deca, {0.0, -2.0e3}, {2e3, 0.0}), half, 1e-9 * half);
}

TEST(AreaInsideBox, RejectsBadBoxesAndPolygons) {
  const Poly square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_THROW(area_inside_box(square, {1, 0}, {0, 1}), std::invalid_argument);
  EXPECT_THROW(area_inside_box(square, {0, 1}, {1, 0}), std::invalid_argument);
  EXPECT_THROW(area_inside_box(square, {0, 0}, {std::numeric_limits<double>::infinity(), 1}),
               std::invalid_argument);
  EXPECT_THROW(area_inside_box(regular_polygon(kMaxPolygonVertices + 1, 1.0), {0, 0}, {1, 1}),
               std::invalid_argument);
  EXPECT_DOUBLE_EQ(area_inside_box(square, {0.5, 0}, {0.5, 1}), 0.0);  // empty box
}

TEST(AreaInsideBox, MatchesBoostForRandomPolygonsAndBoxes) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int partial = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const double r = std::pow(10.0, -3.0 + 2.0 * unit(rng));
    const double a = 2 * std::numbers::pi * unit(rng);
    Poly poly = regular_polygon(3 + trial % 12, r);
    const Vec2 centre{unit(rng), unit(rng)};
    for (Vec2& v : poly) v = centre + rotate(v, std::cos(a), std::sin(a));
    // Boxes with sides near the polygon so that most cut it.
    const Vec2 lo{centre.x - 2 * r * unit(rng), centre.y - 2 * r * unit(rng)};
    const Vec2 hi{centre.x + 2 * r * unit(rng), centre.y + 2 * r * unit(rng)};
    const Poly box{lo, {hi.x, lo.y}, hi, {lo.x, hi.y}};
    const double expected = testing::reference_overlap_area(poly, box);
    const double area = polygon_area(poly);
    // A few roundings per vertex on coordinates of size ~1 m (Boost's world coordinates):
    // eps * 1 m * perimeter ~ 1e-15 m * r; 64 eps leaves room for the formulae.
    EXPECT_NEAR(area_inside_box(poly, lo, hi), expected,
                64 * std::numeric_limits<double>::epsilon() * 2.0 * 8 * r)
        << trial;
    partial += expected > 0.0 && expected < 0.99 * area;
  }
  EXPECT_GT(partial, 2000);
}

}  // namespace
}  // namespace edwards
