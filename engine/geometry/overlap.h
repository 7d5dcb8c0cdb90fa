#pragma once

#include <cstdint>
#include <span>

#include "engine/geometry/vec2.h"

namespace edwards {

// What the narrow phase keeps per pair between steps to find the answer fast (closest-feature
// warm start in the spirit of Lin-Canny). It never changes the result, only the work done:
// convex_overlap gives the same numbers with a fresh cache.
struct OverlapCache {
  // Last separating axis: an edge index of p (axis_of_p) or of q, or -1 if none known. Bytes
  // only (edges < kMaxPolygonVertices = 64), so that a contact record fits one cache line.
  std::int8_t separating_edge = -1;
  bool axis_of_p = true;
  // Last light contact's crossing edges (p's edge where p enters q, p's edge where it leaves,
  // q's edge where q enters p, q's edge where it leaves), or -1: a guess that is verified.
  std::int8_t lens_p_in = -1;
  std::int8_t lens_p_out = -1;
  std::int8_t lens_q_in = -1;
  std::int8_t lens_q_out = -1;
};

// The overlap of two convex polygons as the contact law needs it (paper, "Simulation method").
struct Overlap {
  // Area A of the overlap polygon; 0 when the polygons are apart or merely touch.
  double area = 0.0;
  // The two points where the boundaries cross: the contact line is c1-c2, the contact point its
  // midpoint. When the boundaries cross at more than two points (deep, unphysical overlaps),
  // these are the two crossings farthest apart.
  // Orientation: walking the overlap counter-clockwise, p's boundary runs from c1 to c2, so
  // perp(c2 - c1) points from q towards p (the direction of the force on p). Where an edge of
  // p lies exactly on an edge of q, that stretch counts as p's boundary.
  Vec2 c1;
  Vec2 c2;
  // Number of boundary crossings found (0 when apart or when one polygon contains the other).
  int crossings = 0;
  // True if one polygon lies wholly inside the other (area > 0 but no crossing): an error in
  // the scene, reported by the caller, never turned into a force.
  bool contained = false;
};

// Overlap of convex polygons p and q, both counter-clockwise (world coordinates), each with
// 3..kMaxPolygonVertices vertices (std::invalid_argument otherwise). No heap allocation.
Overlap convex_overlap(std::span<const Vec2> p, std::span<const Vec2> q, OverlapCache& cache);

// The same with the pair's size given: `scale` bounds the L1 size of the two polygons' common
// bounding box within a small factor (the world passes 4 (r_i + r_j)). The sign margins of the
// direct construction are relative to it, so the answer depends on p, q and scale only (not
// on the cache). scale 0, and the overload above, take the exact L1 size, at the cost of a
// pass over both polygons.
Overlap convex_overlap(std::span<const Vec2> p, std::span<const Vec2> q, double scale,
                       OverlapCache& cache);

// The same without a warm start.
Overlap convex_overlap(std::span<const Vec2> p, std::span<const Vec2> q);

}  // namespace edwards
