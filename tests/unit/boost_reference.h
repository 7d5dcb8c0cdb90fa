#pragma once

// Independent reference geometry for the tests: Boost.Geometry, never used by the engine.

// Boost 1.74 by default rescales coordinates to an integer grid for robustness, which limits
// its results to ~1e-8 relative: exact floating point arithmetic makes it a sharper reference.
#define BOOST_GEOMETRY_NO_ROBUSTNESS

// GCC 12 sees a false "maybe uninitialized" inside Boost 1.74's rescale policy once it is
// inlined here; the warning is about Boost's code, not ours.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <boost/multiprecision/cpp_bin_float.hpp>
#include <span>
#include <vector>

#include "engine/geometry/vec2.h"

namespace edwards::testing {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
// Counter-clockwise, closed rings (the engine's orientation).
using BPolygon = bg::model::polygon<BPoint, false, true>;
using BMultiPolygon = bg::model::multi_polygon<BPolygon>;
using BLinestring = bg::model::linestring<BPoint>;
using BMultiPoint = bg::model::multi_point<BPoint>;

inline BPolygon to_boost(std::span<const Vec2> vertices) {
  BPolygon poly;
  for (const Vec2 v : vertices) bg::append(poly.outer(), BPoint(v.x, v.y));
  bg::append(poly.outer(), BPoint(vertices[0].x, vertices[0].y));
  return poly;
}

inline BLinestring boundary_of(std::span<const Vec2> vertices) {
  BLinestring line;
  for (const Vec2 v : vertices) bg::append(line, BPoint(v.x, v.y));
  bg::append(line, BPoint(vertices[0].x, vertices[0].y));
  return line;
}

// Area of the intersection by Boost's overlay algorithm.
inline double reference_overlap_area(std::span<const Vec2> p, std::span<const Vec2> q) {
  BMultiPolygon out;
  bg::intersection(to_boost(p), to_boost(q), out);
  return bg::area(out);
}

// The same with 50-digit coordinates: Boost's double overlay drops slivers of area near
// eps times the squared coordinates (a vertex poking 1e-8 of the size into an edge), which
// this one keeps. The doubles convert exactly; slow, so only for light contacts.
struct PreciseOverlap {
  double area = 0.0;
  double perimeter = 0.0;
};

inline PreciseOverlap precise_overlap(std::span<const Vec2> p, std::span<const Vec2> q) {
  using Real = boost::multiprecision::cpp_bin_float_50;
  using Point = bg::model::d2::point_xy<Real>;
  using Polygon = bg::model::polygon<Point, false, true>;
  auto convert = [](std::span<const Vec2> vertices) {
    Polygon poly;
    for (const Vec2 v : vertices) bg::append(poly.outer(), Point(v.x, v.y));
    bg::append(poly.outer(), Point(vertices[0].x, vertices[0].y));
    return poly;
  };
  bg::model::multi_polygon<Polygon> out;
  bg::intersection(convert(p), convert(q), out);
  return {static_cast<double>(bg::area(out)), static_cast<double>(bg::perimeter(out))};
}

// Points where the two boundaries cross, by Boost's linestring intersection.
inline std::vector<Vec2> reference_boundary_crossings(std::span<const Vec2> p,
                                                      std::span<const Vec2> q) {
  BMultiPoint points;
  bg::intersection(boundary_of(p), boundary_of(q), points);
  std::vector<Vec2> result;
  for (const BPoint& b : points) result.push_back({b.x(), b.y()});
  return result;
}

// Convex hull, counter-clockwise, without the closing repeat.
inline std::vector<Vec2> convex_hull_of(std::span<const Vec2> points) {
  BMultiPoint cloud;
  for (const Vec2 v : points) bg::append(cloud, BPoint(v.x, v.y));
  BPolygon hull;
  bg::convex_hull(cloud, hull);
  std::vector<Vec2> result;
  for (const BPoint& b : hull.outer()) result.push_back({b.x(), b.y()});
  if (result.size() > 1) result.pop_back();
  return result;
}

}  // namespace edwards::testing

#pragma GCC diagnostic pop
