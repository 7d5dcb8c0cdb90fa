#pragma once

#include <span>

#include "engine/geometry/vec2.h"

namespace edwards {

// Exact area of the part of a convex polygon (counter-clockwise, at most kMaxPolygonVertices
// vertices) inside the axis-aligned rectangle [lower_left, upper_right]: used to measure the
// volume fraction phi in a test square. Throws std::invalid_argument for a box with
// upper_right < lower_left in either coordinate or non-finite corners, or too many vertices.
double area_inside_box(std::span<const Vec2> polygon, Vec2 lower_left, Vec2 upper_right);

}  // namespace edwards
