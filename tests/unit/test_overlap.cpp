#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "engine/geometry/overlap.h"
#include "engine/geometry/polygon.h"
#include "tests/unit/boost_reference.h"

namespace edwards {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kEps = std::numeric_limits<double>::epsilon();

using Poly = std::vector<Vec2>;

Poly placed(const Poly& base, double angle, Vec2 centre) {
  Poly out;
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  for (const Vec2 v : base) out.push_back(centre + rotate(v, c, s));
  return out;
}

Poly rectangle(Vec2 lo, Vec2 hi) { return {lo, {hi.x, lo.y}, hi, {lo.x, hi.y}}; }

double support(const Poly& poly, Vec2 u) {
  double h = -std::numeric_limits<double>::infinity();
  for (const Vec2 v : poly) h = std::max(h, dot(v, u));
  return h;
}

// `base` (centred at the origin) moved to anchor + s u so that its projection on the unit
// vector u overlaps the projection of p by `depth`: near-touching for small depths when the
// extreme points meet, sometimes apart.
Poly pushed_against(const Poly& p, const Poly& base, Vec2 u, double depth, Vec2 anchor = {}) {
  const double s = support(p, u) - dot(anchor, u) + support(base, -u) - depth;
  Poly out = base;
  for (Vec2& v : out) v += anchor + s * u;
  return out;
}

// `base` (centred at the origin) moved to anchor + (s - depth) u, where s is where it first
// touches p coming from far along u (bisection with Boost's intersects, so the placement is
// independent of the code under test). anchor must lie inside p.
Poly sunk_into(const Poly& p, const Poly& base, Vec2 u, double depth, Vec2 anchor) {
  auto moved_to = [&](double s) {
    Poly out = base;
    for (Vec2& v : out) v += anchor + s * u;
    return out;
  };
  const testing::BPolygon bp = testing::to_boost(p);
  double lo = 0.0;  // overlapping: q centred on the anchor inside p
  double hi = support(p, u) - dot(anchor, u) + support(base, -u);  // projections apart
  for (int i = 0; i < 80 && hi - lo > 1e-17 * (hi + 1.0); ++i) {
    const double mid = 0.5 * (lo + hi);
    (testing::bg::intersects(bp, testing::to_boost(moved_to(mid))) ? lo : hi) = mid;
  }
  return moved_to(hi - depth);
}

// A random anchor near the centroid of p, inside it.
Vec2 anchor_in(const Poly& p, double spread, double random1) {
  const Vec2 c = polygon_centroid(p);
  const Vec2 a = c + Vec2{spread * (random1 - 0.5), 0.0};
  return testing::bg::within(testing::BPoint(a.x, a.y), testing::to_boost(p)) ? a : c;
}

double scale_of(const Poly& p, const Poly& q) {
  return std::min(std::abs(polygon_area(p)), std::abs(polygon_area(q)));
}

bool bit_identical(const Overlap& a, const Overlap& b) {
  return std::memcmp(&a.area, &b.area, sizeof(double)) == 0 &&
         std::memcmp(&a.c1, &b.c1, sizeof(Vec2)) == 0 &&
         std::memcmp(&a.c2, &b.c2, sizeof(Vec2)) == 0 && a.crossings == b.crossings &&
         a.contained == b.contained;
}

void expect_near_point(Vec2 a, Vec2 b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
}

// ---------------------------------------------------------------------------------------------
// Hand-computed cases.

TEST(ConvexOverlap, AxisAlignedSquaresOverlapInKnownRectangle) {
  const Poly p = rectangle({0, 0}, {2, 2});
  const Poly q = rectangle({1.5, 0.5}, {3, 3});
  const Overlap o = convex_overlap(p, q);
  EXPECT_DOUBLE_EQ(o.area, 0.5 * 1.5);
  EXPECT_EQ(o.crossings, 2);
  EXPECT_FALSE(o.contained);
  // Walking the overlap counter-clockwise, p's boundary (x = 2, then y = 2) runs from c1 to c2.
  expect_near_point(o.c1, {2.0, 0.5}, 1e-15);
  expect_near_point(o.c2, {1.5, 2.0}, 1e-15);
  // Swapping the polygons swaps the crossings: -perp(c2 - c1) always points from p into q.
  const Overlap r = convex_overlap(q, p);
  EXPECT_DOUBLE_EQ(r.area, o.area);
  expect_near_point(r.c1, o.c2, 1e-15);
  expect_near_point(r.c2, o.c1, 1e-15);
}

TEST(ConvexOverlap, SeparatedPolygonsGiveNothing) {
  const Poly p = regular_polygon(10, 0.009);
  const Poly q = placed(regular_polygon(10, 0.0063), 0.3, {0.02, 0.001});
  const Overlap o = convex_overlap(p, q);
  EXPECT_EQ(o.area, 0.0);
  EXPECT_EQ(o.crossings, 0);
  EXPECT_FALSE(o.contained);
}

TEST(ConvexOverlap, TouchingAlongAnEdgeOrAtAPointGivesNothing) {
  const Poly p = rectangle({0, 0}, {1, 1});
  for (const Poly& q : {rectangle({1, 0.25}, {2, 0.75}), rectangle({1, 1}, {2, 2}),
                        rectangle({-1, 1}, {2, 3}), Poly{{0.5, 1}, {1.5, 2}, {-0.5, 2}}}) {
    const Overlap o = convex_overlap(p, q);
    EXPECT_EQ(o.area, 0.0);
    EXPECT_EQ(o.crossings, 0);
    EXPECT_FALSE(o.contained);
    EXPECT_EQ(convex_overlap(q, p).area, 0.0);
  }
}

TEST(ConvexOverlap, VertexExactlyOnAnEdge) {
  // Triangle with vertex A on the square's top edge, B inside, C outside beyond the corner.
  const Poly q = rectangle({0, 0}, {1, 1});
  const Poly p{{0.5, 1.0}, {0.8, 0.5}, {1.5, 1.5}};
  const Overlap o = convex_overlap(p, q);
  // Edge B-C leaves the square at X = (1, 0.5 + 2/7); overlap = A, B, X, corner (1, 1).
  const Vec2 x{1.0, 0.5 + 2.0 / 7.0};
  const double expected = 0.5 * std::abs(cross(Vec2{0.3, -0.5}, Vec2{0.5, x.y - 1.0})) +
                          0.5 * std::abs(cross(Vec2{0.5, x.y - 1.0}, Vec2{0.5, 0.0}));
  EXPECT_NEAR(o.area, expected, 1e-15);
  EXPECT_NEAR(o.area, testing::reference_overlap_area(p, q), 1e-15);
  EXPECT_EQ(o.crossings, 2);
  expect_near_point(o.c1, {0.5, 1.0}, 1e-15);  // p's boundary re-enters at A
  expect_near_point(o.c2, x, 1e-15);
}

TEST(ConvexOverlap, VertexOnEdgeFromInsideIsContained) {
  // Diamond inside the square, one vertex exactly on the square's right edge.
  const Poly q = rectangle({0, 0}, {1, 1});
  const Poly p{{1.0, 0.5}, {0.5, 0.9}, {0.1, 0.5}, {0.5, 0.1}};
  const Overlap o = convex_overlap(p, q);
  EXPECT_NEAR(o.area, polygon_area(p), 1e-16);
  EXPECT_TRUE(o.contained);
  EXPECT_EQ(o.crossings, 0);
}

TEST(ConvexOverlap, DecagonSunkFlatIntoWall) {
  // Decagon edge 7-8 is horizontal at y = -R cos 18 deg; the wall's top is d above it. The
  // neighbouring edges rise at 36 deg: A(d) = s d + d^2 cot 36, L = s + 2 d cot 36.
  const double r = 0.009;
  const double s = 2 * r * std::sin(kPi / 10);
  const double cot36 = 1.0 / std::tan(kPi / 5);
  const Poly deca = regular_polygon(10, r);
  const double bottom = -r * std::cos(kPi / 10);
  for (const double d : {1e-7, 1e-5, 1e-4, 1e-3}) {
    const Poly wall = rectangle({-1.0, bottom + d - 0.05}, {1.0, bottom + d});
    const Overlap o = convex_overlap(deca, wall);
    const double area = s * d + d * d * cot36;
    const double width = s + 2 * d * cot36;
    // Vertices good to a few eps times the grain size: area to ~eps r L absolute.
    const double tolerance = 8 * kEps * r * width + 1e-14 * area;
    EXPECT_NEAR(o.area, area, tolerance) << d;
    EXPECT_EQ(o.crossings, 2);
    EXPECT_NEAR(o.c1.x, -width / 2, 1e-15) << d;
    EXPECT_NEAR(o.c2.x, width / 2, 1e-15) << d;
    EXPECT_NEAR(o.c1.y, bottom + d, 1e-17);
    EXPECT_NEAR(o.c2.y, bottom + d, 1e-17);
    // Wall as p: same area, crossings swapped.
    const Overlap w = convex_overlap(wall, deca);
    EXPECT_NEAR(w.area, area, tolerance);
    EXPECT_NEAR(w.c1.x, width / 2, 1e-15);
  }
}

TEST(ConvexOverlap, ParallelFacesOfTwoDecagons) {
  // Decagon q rotated by 36 deg has a flat top edge (vertices 2, 3 of the base shape at
  // 108 and 144 deg ... after rotation at 72+36 = 108? use the facing edges directly): place
  // two decagons face to face and sink them by d; the lens is the two trapezoids' union.
  const double r = 0.009;
  const double h = r * std::cos(kPi / 10);  // apothem
  const double s = 2 * r * std::sin(kPi / 10);
  const double cot36 = 1.0 / std::tan(kPi / 5);
  const Poly p = placed(regular_polygon(10, r), kPi / 10, {0, 0});  // flat faces at x = +-h
  for (const double d : {1e-6, 1e-4}) {
    const Poly q = placed(regular_polygon(10, r), kPi / 10, {2 * h - d, 0});
    const Overlap o = convex_overlap(p, q);
    // Overlap: hexagon symmetric about x = h - d/2, two trapezoids of height d/2 each.
    const double half = d / 2;
    const double area = 2 * (s * half + half * half * cot36);
    EXPECT_NEAR(o.area, area, 1e-12 * area);
    EXPECT_EQ(o.crossings, 2);
    EXPECT_NEAR(o.c1.x, h - half, 1e-15);
    EXPECT_NEAR(o.c2.x, h - half, 1e-15);
    EXPECT_NEAR(o.c1.y, -(s / 2 + half * cot36), 1e-15);
    EXPECT_NEAR(o.c2.y, s / 2 + half * cot36, 1e-15);
  }
}

TEST(ConvexOverlap, ExactlyCollinearOverlappingEdges) {
  // Bottom and top edges lie on the same lines. The shared edges follow p's boundary by
  // convention, so the boundary switches at q's corners (1, 0) and (1, 2): the contact line is
  // q's left edge and its normal is along x, the direction the squares overlap in.
  const Poly p = rectangle({0, 0}, {2, 2});
  const Poly q = rectangle({1, 0}, {3, 2});
  const Overlap o = convex_overlap(p, q);
  EXPECT_DOUBLE_EQ(o.area, 2.0);
  EXPECT_EQ(o.crossings, 2);
  EXPECT_FALSE(o.contained);
  expect_near_point(o.c1, {1.0, 0.0}, 0.0);
  expect_near_point(o.c2, {1.0, 2.0}, 0.0);
  // One shared edge only.
  const Overlap h = convex_overlap(p, rectangle({1, 0}, {3, 1}));
  EXPECT_DOUBLE_EQ(h.area, 1.0);
  EXPECT_EQ(h.crossings, 2);
}

TEST(ConvexOverlap, OnePolygonInsideTheOther) {
  const Poly big = regular_polygon(10, 0.009);
  const Poly small = placed(regular_polygon(6, 0.002), 0.4, {0.001, -0.002});
  for (const bool swap : {false, true}) {
    const Overlap o = swap ? convex_overlap(small, big) : convex_overlap(big, small);
    EXPECT_TRUE(o.contained);
    EXPECT_EQ(o.crossings, 0);
    EXPECT_NEAR(o.area, polygon_area(small), 1e-15 * polygon_area(small));
  }
}

TEST(ConvexOverlap, IdenticalPolygons) {
  const Poly p = placed(regular_polygon(10, 0.009), 0.7, {0.3, -0.2});
  const Overlap o = convex_overlap(p, p);
  EXPECT_TRUE(o.contained);
  EXPECT_EQ(o.crossings, 0);
  EXPECT_NEAR(o.area, polygon_area(p), 1e-14 * polygon_area(p));
}

TEST(ConvexOverlap, TinyOverlapNearAndFarFromOrigin) {
  // Depth 1e-12 of the radius. Each computed vertex is off by a few eps times the coordinate
  // size relative to the local origin (the wall reaches 1 m from the grain), so the area is
  // good to ~ eps * 1 m * L: relative 1e-2 here, far below anything that matters for a force.
  const double r = 0.009;
  const double s = 2 * r * std::sin(kPi / 10);
  const double bottom = -r * std::cos(kPi / 10);
  const double d = 1e-12 * r;
  for (const Vec2 offset : {Vec2{0, 0}, Vec2{0.37, -0.11}, Vec2{3.0, 1.5}}) {
    Poly deca = regular_polygon(10, r);
    for (Vec2& v : deca) v += offset;
    Poly wall = rectangle({-1.0, bottom + d - 0.05}, {1.0, bottom + d});
    for (Vec2& v : wall) v += offset;
    const Overlap o = convex_overlap(deca, wall);
    const double coordinate_scale = 1.0 + std::max(std::abs(offset.x), std::abs(offset.y));
    EXPECT_NEAR(o.area, s * d, 32 * kEps * coordinate_scale * s) << offset.x;
    EXPECT_GT(o.area, 0.0);
    EXPECT_EQ(o.crossings, 2);
    EXPECT_NEAR(o.c1.x - offset.x, -s / 2, 1e-12);
    EXPECT_NEAR(o.c2.x - offset.x, s / 2, 1e-12);
  }
  // Two decagons: only the grains' own size enters, relative error ~ eps r / d = 1e-4.
  const double h = r * std::cos(kPi / 10);
  const Poly p = placed(regular_polygon(10, r), kPi / 10, {0, 0});
  const Poly q = placed(regular_polygon(10, r), kPi / 10, {2 * h - d, 0});
  const Overlap o = convex_overlap(p, q);
  EXPECT_NEAR(o.area, s * d, 1e-3 * s * d);
}

TEST(ConvexOverlap, NearTouchingNeverGivesNanOrNegativeArea) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Poly deca = regular_polygon(10, 0.009);
  const Poly small = regular_polygon(10, 0.0063);
  int positive = 0;
  const double side = 2 * 0.009 * std::sin(kPi / 10);
  for (int trial = 0; trial < 4000; ++trial) {
    const double angle = 2 * kPi * unit(rng);
    const Vec2 centre{0.2 * unit(rng), 0.2 * unit(rng)};
    const Poly p = placed(deca, angle, centre);
    // q meets the face of p's edge 0 (outward normal at angle + pi/10), face on face for
    // trial % 4 == 0 (q's edge 0 turned to face it), vertex on face otherwise.
    const double normal_angle = angle + kPi / 10;
    const Vec2 u{std::cos(normal_angle), std::sin(normal_angle)};
    const Vec2 along = perp(u);
    const double spin = trial % 4 == 0 ? normal_angle + kPi - kPi / 10 : 2 * kPi * unit(rng);
    const Vec2 anchor = 0.5 * (p[0] + p[1]) + (0.6 * side * (unit(rng) - 0.5)) * along;
    // Round-off scale depths on either side of touching.
    const double depth = (unit(rng) - 0.5) * 1e-16 * std::pow(10.0, 4 * unit(rng));
    const Poly q = pushed_against(p, placed(small, spin, {0, 0}), u, depth, anchor);
    const Overlap o = convex_overlap(p, q);
    ASSERT_TRUE(std::isfinite(o.area));
    ASSERT_GE(o.area, 0.0);
    ASSERT_TRUE(std::isfinite(o.c1.x) && std::isfinite(o.c1.y));
    ASSERT_TRUE(std::isfinite(o.c2.x) && std::isfinite(o.c2.y));
    ASSERT_FALSE(o.contained);
    // Area of a sliver of depth |depth| can't exceed depth times the grains' width.
    ASSERT_LE(o.area, 0.04 * (std::abs(depth) + 1e-17));
    positive += o.area > 0.0;
  }
  EXPECT_GT(positive, 100);  // the sweep did reach overlapping configurations
}

TEST(ConvexOverlap, RejectsTooFewOrTooManyVertices) {
  const Poly p = regular_polygon(10, 1.0);
  const Poly two{{0, 0}, {1, 0}};
  const Poly many = regular_polygon(kMaxPolygonVertices + 1, 1.0);
  EXPECT_THROW(convex_overlap(p, two), std::invalid_argument);
  EXPECT_THROW(convex_overlap(many, p), std::invalid_argument);
  EXPECT_NO_THROW(convex_overlap(regular_polygon(kMaxPolygonVertices, 1.0), p));
}

// ---------------------------------------------------------------------------------------------
// Warm start.

TEST(OverlapCache, RemembersSeparatingAxisAndForgetsItOnContact) {
  const Poly p = regular_polygon(10, 0.009);
  OverlapCache cache;
  const Poly apart = placed(regular_polygon(10, 0.0063), 0.2, {0.03, 0.0});
  EXPECT_EQ(convex_overlap(p, apart, cache).area, 0.0);
  ASSERT_GE(cache.separating_edge, 0);
  const OverlapCache kept = cache;
  EXPECT_EQ(convex_overlap(p, apart, cache).area, 0.0);
  EXPECT_EQ(cache.separating_edge, kept.separating_edge);  // warm hit keeps the axis
  const Poly touching = placed(regular_polygon(10, 0.0063), 0.2, {0.014, 0.0});
  EXPECT_GT(convex_overlap(p, touching, cache).area, 0.0);
  EXPECT_EQ(cache.separating_edge, -1);
}

TEST(OverlapCache, NeverChangesTheResult) {
  // A pair drifting in and out of contact: every call with the carried cache must give the
  // same bits as a fresh computation, and a stale cache from another pair must not matter.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int warm_hits = 0;
  int contacts = 0;
  for (int pair = 0; pair < 200; ++pair) {
    const int n = 3 + static_cast<int>(unit(rng) * 10);
    const int m = 3 + static_cast<int>(unit(rng) * 10);
    const Poly a = regular_polygon(n, 0.009);
    const Poly b = regular_polygon(m, 0.0063);
    OverlapCache cache;
    double angle_a = 2 * kPi * unit(rng);
    double angle_b = 2 * kPi * unit(rng);
    double distance = 0.0153 * (0.8 + 0.4 * unit(rng));
    for (int step = 0; step < 50; ++step) {
      angle_a += 0.05 * (unit(rng) - 0.5);
      angle_b += 0.05 * (unit(rng) - 0.5);
      distance += 0.0005 * (unit(rng) - 0.5);
      const Poly p = placed(a, angle_a, {0.0, 0.0});
      const Poly q = placed(b, angle_b, {distance, 0.001});
      const bool warm = cache.separating_edge >= 0;
      const Overlap with_cache = convex_overlap(p, q, cache);
      const Overlap fresh = convex_overlap(p, q);
      ASSERT_TRUE(bit_identical(with_cache, fresh)) << pair << " " << step;
      OverlapCache stale{static_cast<std::int8_t>(step % 3), step % 2 == 0};
      ASSERT_TRUE(bit_identical(convex_overlap(p, q, stale), fresh));
      warm_hits += warm && fresh.area == 0.0;
      contacts += fresh.area > 0.0;
    }
  }
  EXPECT_GT(warm_hits, 500);
  EXPECT_GT(contacts, 500);
}

TEST(OverlapCache, LensHintNeverChangesTheResult) {
  // Light contacts drifting so that vertices enter and leave the overlap: the crossing edges
  // carried in the cache, a random guess and a hint from another pair must all give the bits
  // of a fresh call.
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Poly wall = rectangle({-0.025, -1.0}, {0.025, 1.0});
  OverlapCache other;
  int contacts = 0;
  for (int pair = 0; pair < 100; ++pair) {
    const bool on_wall = pair % 4 == 0;
    const Poly a = on_wall ? wall : regular_polygon(3 + pair % 10, 0.009);
    const Poly b = regular_polygon(10, 0.0063);
    OverlapCache cache;
    OverlapCache scaled_cache;  // carried along with the world's scale, as World does
    const double scale = 4.0 * (0.009 + 0.0063);
    double spin = 2 * kPi * unit(rng);
    double direction = 2 * kPi * unit(rng);
    const double depth = 0.0063 * std::pow(10.0, -7.0 + 5.0 * unit(rng));
    for (int step = 0; step < 20; ++step) {
      spin += 0.02 * (unit(rng) - 0.5);
      direction += 0.02 * (unit(rng) - 0.5);
      const Vec2 u{std::cos(direction), std::sin(direction)};
      const Poly q = sunk_into(a, placed(b, spin, {}), u, depth * (0.5 + unit(rng)), {});
      const Overlap fresh = convex_overlap(a, q);
      ASSERT_TRUE(bit_identical(convex_overlap(a, q, cache), fresh)) << pair << " " << step;
      ASSERT_TRUE(bit_identical(convex_overlap(a, q, other), fresh)) << pair << " " << step;
      OverlapCache guess;
      guess.lens_p_in = static_cast<std::int8_t>(unit(rng) * 12);
      guess.lens_p_out = static_cast<std::int8_t>(unit(rng) * 12);
      guess.lens_q_in = static_cast<std::int8_t>(unit(rng) * 12);
      guess.lens_q_out = static_cast<std::int8_t>(unit(rng) * 12);
      ASSERT_TRUE(bit_identical(convex_overlap(a, q, guess), fresh)) << pair << " " << step;
      // The guess that a fresh call stores, tried again after a small move.
      OverlapCache stored;
      convex_overlap(a, q, stored);
      Poly moved = q;
      for (Vec2& v : moved) v += 0.1 * depth * perp(u);
      ASSERT_TRUE(bit_identical(convex_overlap(a, moved, stored), convex_overlap(a, moved)));
      // With the scale given: the carried cache and a guess give a fresh call's bits, and the
      // answer is the exact-extent one up to the rounding (the margins differ).
      OverlapCache fresh_cache;
      const Overlap scaled = convex_overlap(a, q, scale, fresh_cache);
      ASSERT_TRUE(bit_identical(convex_overlap(a, q, scale, scaled_cache), scaled));
      ASSERT_TRUE(bit_identical(convex_overlap(a, q, scale, guess), scaled));
      ASSERT_EQ(scaled.crossings, fresh.crossings);
      ASSERT_NEAR(scaled.area, fresh.area, 1e-13 * 0.0063 * 0.0063);
      contacts += fresh.crossings == 2;
    }
  }
  std::printf("lens hints: %d contacts\n", contacts);
  EXPECT_GT(contacts, 1900);
}

// ---------------------------------------------------------------------------------------------
// The direct construction's limits: light contacts on either side of the crossing-angle and
// depth limits where it hands over to the clipper must agree with the 50-digit overlap and
// change smoothly across the limits.

void expect_matches_precise(const Poly& p, const Poly& q, double crossing_tolerance) {
  const Overlap o = convex_overlap(p, q);
  const testing::PreciseOverlap precise = testing::precise_overlap(p, q);
  double extent = 0.0;
  for (const Vec2 v : p) extent = std::max({extent, std::abs(v.x), std::abs(v.y)});
  for (const Vec2 v : q) extent = std::max({extent, std::abs(v.x), std::abs(v.y)});
  ASSERT_EQ(o.area > 0.0, precise.area > 0.0) << o.area << " " << precise.area;
  ASSERT_NEAR(o.area, precise.area, 64 * kEps * extent * precise.perimeter);
  if (precise.area <= 0.0) return;
  ASSERT_EQ(o.crossings, 2);
  ASSERT_FALSE(o.contained);
  const std::vector<Vec2> points = testing::reference_boundary_crossings(p, q);
  if (points.size() == 2) {
    const double direct = std::max(length(o.c1 - points[0]), length(o.c2 - points[1]));
    const double swapped = std::max(length(o.c1 - points[1]), length(o.c2 - points[0]));
    ASSERT_LE(std::min(direct, swapped), crossing_tolerance);
  }
  // Orientation: perp(c2 - c1) points from q into p.
  EXPECT_GT(dot(perp(o.c2 - o.c1), polygon_centroid(p) - o.c1), 0.0);
  EXPECT_LT(dot(perp(o.c2 - o.c1), polygon_centroid(q) - o.c1), 0.0);
  OverlapCache cache;
  ASSERT_TRUE(bit_identical(convex_overlap(p, q, cache), o));
  ASSERT_TRUE(bit_identical(convex_overlap(p, q, cache), o));  // with the stored crossing edges
}

TEST(ConvexOverlapDirect, TiltSweepAcrossTheCrossingAngleLimit) {
  // A decagon face down on a wall, tilted by phi about the face's midpoint and sunk so that
  // the face crosses the wall's face at a quarter of its length: the crossing angle is phi,
  // below and above the direct construction's limit of 1e-3.
  const double r = 0.009;
  const double s = 2 * r * std::sin(kPi / 10);
  const Poly base = placed(regular_polygon(10, r), -kPi / 2 - kPi / 10, {});  // edge 0 at bottom
  for (const double phi : {1e-6, 1e-4, 5e-4, 9.9e-4, 1e-3, 1.01e-3, 2e-3, 1e-2, 0.1}) {
    for (const double sign : {1.0, -1.0}) {
      Poly deca = placed(base, sign * phi, {});
      const Vec2 mid = 0.5 * (deca[0] + deca[1]);
      for (Vec2& v : deca) v += Vec2{0.3, 0.2} - mid;
      // The wall's top at the height the tilted face reaches a quarter of the way along.
      const double top = 0.2 + 0.25 * s * std::sin(phi);
      const Poly wall = rectangle({-0.7, top - 0.05}, {1.3, top});
      const double tolerance = 64 * kEps * 2.0 / std::sin(phi) + 1e-15;
      expect_matches_precise(deca, wall, tolerance);
      if (::testing::Test::HasFatalFailure()) return;
      expect_matches_precise(wall, deca, tolerance);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

TEST(ConvexOverlapDirect, DepthSweepAcrossTheMarginLimit) {
  // Decagon pairs and a decagon on a wall sunk from 1e-3 of the radius down to round-off:
  // the direct construction hands over near 1e-10 of the coordinates' extent.
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Poly wall_base = rectangle({-0.025, -1.0}, {0.025, 1.0});
  for (int trial = 0; trial < 60; ++trial) {
    const bool on_wall = trial % 3 == 0;
    const Poly p =
        on_wall ? placed(wall_base, 2 * kPi * unit(rng), {unit(rng), unit(rng)})
                : placed(regular_polygon(10, 0.009), 2 * kPi * unit(rng), {unit(rng), unit(rng)});
    const Poly base = placed(regular_polygon(10, 0.0063), 2 * kPi * unit(rng), {});
    const double angle = 2 * kPi * unit(rng);
    const Vec2 anchor = anchor_in(p, 0.002, unit(rng));
    for (double depth = 1e-3; depth > 1e-13; depth *= 0.1) {
      const Poly q = sunk_into(p, base, {std::cos(angle), std::sin(angle)}, 0.0063 * depth, anchor);
      expect_matches_precise(p, q, 1e-9 * 0.0063);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Against Boost.Geometry.

struct Comparison {
  int pairs = 0;
  int overlapping = 0;
  int crossing_checked = 0;
  double worst_area = 0.0;      // |A - A_boost| / min(area p, area q)
  double worst_crossing = 0.0;  // distance / sqrt(min area)
  int slivers = 0;              // light contacts checked with 50 digits
  double worst_sliver = 0.0;    // their relative area error
};

// The crossing points, when Boost's boundary intersection and ours both give exactly two
// well separated points. A crossing of edges at angle theta is good to ~eps X / sin(theta);
// 1e-9 of the size leaves room for rather flat crossings.
void compare_crossings(const Poly& p, const Poly& q, const Overlap& o, double scale,
                       Comparison& stats) {
  const std::vector<Vec2> points = testing::reference_boundary_crossings(p, q);
  const double length_scale = std::sqrt(scale);
  if (points.size() != 2 || o.crossings != 2) return;
  if (length(points[0] - points[1]) < 1e-6 * length_scale) return;  // sliver: ill-conditioned
  const double direct = std::max(length(o.c1 - points[0]), length(o.c2 - points[1]));
  const double swapped = std::max(length(o.c1 - points[1]), length(o.c2 - points[0]));
  const double distance = std::min(direct, swapped) / length_scale;
  stats.worst_crossing = std::max(stats.worst_crossing, distance);
  ++stats.crossing_checked;
  ASSERT_LE(distance, 1e-9);
}

// Compares one pair: area always; the crossing points when Boost's boundary intersection and
// ours both give exactly two well separated points.
void compare_with_boost(const Poly& p, const Poly& q, Comparison& stats) {
  const Overlap o = convex_overlap(p, q);
  const double reference = testing::reference_overlap_area(p, q);
  const double scale = scale_of(p, q);
  const double error = std::abs(o.area - reference) / scale;
  // Both computations round a few times per vertex on coordinates up to X = the largest
  // coordinate (Boost works in world coordinates) or the larger polygon's size; the overlap's
  // boundary is at most ~L_min long: |error| ~ eps X L_min, relative to the area scale
  // L_min^2 that is eps X / L_min. 64 eps allows for the different formulae.
  double extent = 0.0;
  for (const Vec2 v : p) extent = std::max({extent, std::abs(v.x), std::abs(v.y)});
  for (const Vec2 v : q) extent = std::max({extent, std::abs(v.x), std::abs(v.y)});
  const double area_tolerance = 64 * kEps * extent / std::sqrt(scale);
  ++stats.pairs;
  // Light contacts: Boost's double overlay drops slivers (see precise_overlap), so those are
  // checked against the 50-digit computation. Each computed vertex of ours is off by ~eps X
  // (X the coordinate extent about the clip lines' anchors, up to the wall's 1 m), so the
  // area by ~eps X times the overlap's perimeter: that, with the same 64 for the formulae.
  if (reference < 1e-6 * scale) {
    const testing::PreciseOverlap precise = testing::precise_overlap(p, q);
    ++stats.slivers;
    ASSERT_EQ(o.area > 0.0, precise.area > 0.0) << o.area << " " << precise.area;
    if (precise.area <= 0.0) return;
    ++stats.overlapping;
    const double relative = std::abs(o.area - precise.area) / precise.area;
    stats.worst_sliver = std::max(stats.worst_sliver, relative);
    ASSERT_LE(std::abs(o.area - precise.area), 64 * kEps * extent * precise.perimeter)
        << o.area << " " << precise.area;
    compare_crossings(p, q, o, scale, stats);
    return;
  }
  ASSERT_LE(error, area_tolerance) << "area " << o.area << " boost " << reference;
  stats.worst_area = std::max(stats.worst_area, error);
  if (reference <= 0.0) return;
  ++stats.overlapping;
  compare_crossings(p, q, o, scale, stats);
}

TEST(ConvexOverlapVsBoost, RandomRegularPolygons) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Comparison stats;
  for (int trial = 0; trial < 3000; ++trial) {
    const double rp = std::pow(10.0, -3.0 + 2.0 * unit(rng));
    const double rq = std::pow(10.0, -3.0 + 2.0 * unit(rng));
    const Poly p = placed(regular_polygon(3 + trial % 10, rp), 2 * kPi * unit(rng),
                          {unit(rng) - 0.5, unit(rng) - 0.5});
    const Poly base = placed(regular_polygon(3 + (trial / 10) % 10, rq), 2 * kPi * unit(rng), {});
    const double angle = 2 * kPi * unit(rng);
    // Depths from 1e-8 of the smaller size (light contacts) up to its whole size (deep).
    const double depth = std::min(rp, rq) * std::pow(10.0, -8.0 + 8.0 * unit(rng));
    const Vec2 anchor = anchor_in(p, 0.5 * std::min(rp, rq), unit(rng));
    const Poly q = sunk_into(p, base, {std::cos(angle), std::sin(angle)}, depth, anchor);
    compare_with_boost(p, q, stats);
    if (::testing::Test::HasFatalFailure()) return;
  }
  EXPECT_GT(stats.overlapping, 2800);
  EXPECT_GT(stats.crossing_checked, 2000);
  std::printf(
      "regular: %d pairs, %d overlapping, %d crossings checked, worst area %.2e, worst "
      "crossing %.2e, %d slivers worst %.2e\n",
      stats.pairs, stats.overlapping, stats.crossing_checked, stats.worst_area,
      stats.worst_crossing, stats.slivers, stats.worst_sliver);
}

TEST(ConvexOverlapVsBoost, RandomConvexHulls) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto random_hull = [&](double size) {
    Poly cloud;
    const int count = 3 + static_cast<int>(unit(rng) * 30);
    for (int i = 0; i < count; ++i) {
      cloud.push_back({size * (unit(rng) - 0.5), size * (unit(rng) - 0.5)});
    }
    return testing::convex_hull_of(cloud);
  };
  Comparison stats;
  for (int trial = 0; trial < 3000; ++trial) {
    Poly p = random_hull(std::pow(10.0, -3.0 + 2.0 * unit(rng)));
    Poly base = random_hull(std::pow(10.0, -3.0 + 2.0 * unit(rng)));
    if (p.size() < 3 || base.size() < 3 || !is_convex_ccw(p) || !is_convex_ccw(base)) continue;
    const double angle = 2 * kPi * unit(rng);
    const double size = std::sqrt(scale_of(p, base));
    const double depth = size * std::pow(10.0, -8.0 + 8.5 * unit(rng));
    const Vec2 anchor = anchor_in(p, 0.3 * size, unit(rng));
    const Poly q = sunk_into(p, base, {std::cos(angle), std::sin(angle)}, depth, anchor);
    compare_with_boost(p, q, stats);
    if (::testing::Test::HasFatalFailure()) return;
  }
  EXPECT_GT(stats.overlapping, 2500);
  EXPECT_GT(stats.crossing_checked, 2000);
  std::printf(
      "hulls: %d pairs, %d overlapping, %d crossings checked, worst area %.2e, worst "
      "crossing %.2e, %d slivers worst %.2e\n",
      stats.pairs, stats.overlapping, stats.crossing_checked, stats.worst_area,
      stats.worst_crossing, stats.slivers, stats.worst_sliver);
}

TEST(ConvexOverlapVsBoost, DecagonsAgainstWalls) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Comparison stats;
  const Poly wall_base = rectangle({-0.025, -1.0}, {0.025, 1.0});
  for (int trial = 0; trial < 2000; ++trial) {
    const double wall_angle = 2 * kPi * unit(rng);
    const Poly wall = placed(wall_base, wall_angle, {unit(rng), unit(rng)});
    const double r = unit(rng) < 0.5 ? 0.009 : 0.0063;
    const Poly deca = placed(regular_polygon(10, r), 2 * kPi * unit(rng), {});
    // Against a long face mostly, sometimes near a corner.
    const double tilt = (unit(rng) - 0.5) * (trial % 5 == 0 ? 3.0 : 0.2);
    const double a = wall_angle + (unit(rng) < 0.5 ? 0.0 : kPi) + tilt;
    const double depth = r * std::pow(10.0, -8.0 + 7.5 * unit(rng));
    const Vec2 anchor = anchor_in(wall, 0.02, unit(rng));
    const Poly q = sunk_into(wall, deca, {std::cos(a), std::sin(a)}, depth, anchor);
    if (trial % 2 == 0) {
      compare_with_boost(q, wall, stats);
    } else {
      compare_with_boost(wall, q, stats);
    }
    if (::testing::Test::HasFatalFailure()) return;
  }
  EXPECT_GT(stats.overlapping, 1900);
  EXPECT_GT(stats.crossing_checked, 1400);
  std::printf(
      "walls: %d pairs, %d overlapping, %d crossings checked, worst area %.2e, worst "
      "crossing %.2e, %d slivers worst %.2e\n",
      stats.pairs, stats.overlapping, stats.crossing_checked, stats.worst_area,
      stats.worst_crossing, stats.slivers, stats.worst_sliver);
}

TEST(ConvexOverlapVsBoost, CrossingCountMatchesForDeepOverlaps) {
  // Deep overlaps of similar polygons cross many times: count and farthest pair.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int many = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Poly p = placed(regular_polygon(3 + trial % 10, 0.01), 2 * kPi * unit(rng), {});
    const Poly q = placed(regular_polygon(3 + (trial / 10) % 10, 0.01 * (0.8 + 0.4 * unit(rng))),
                          2 * kPi * unit(rng), {0.004 * unit(rng), 0.004 * unit(rng)});
    const Overlap o = convex_overlap(p, q);
    const std::vector<Vec2> points = testing::reference_boundary_crossings(p, q);
    ASSERT_EQ(o.crossings, static_cast<int>(points.size())) << trial;
    if (points.size() < 2) continue;
    many += points.size() > 2;
    double farthest = 0.0;
    for (const Vec2 a : points) {
      for (const Vec2 b : points) farthest = std::max(farthest, length(a - b));
    }
    EXPECT_NEAR(length(o.c1 - o.c2), farthest, 1e-12);
  }
  EXPECT_GT(many, 200);
}

}  // namespace
}  // namespace edwards
