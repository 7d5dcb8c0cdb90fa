#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "engine/geometry/vec2.h"

namespace edwards {

// Largest vertex count the narrow phase accepts (its work buffers live on the stack). Grains are
// decagons and walls are rectangles, so this is far more than the scenes need.
inline constexpr int kMaxPolygonVertices = 64;

// Vertices of a regular polygon with `sides` >= 3 and circumradius `circumradius` > 0, centred
// at the origin, counter-clockwise, vertex 0 on the +x axis (docs/physics.md, decision 8).
std::vector<Vec2> regular_polygon(int sides, double circumradius);

// Signed area (positive for counter-clockwise vertices), by the shoelace formula taken
// relative to the first vertex so that small polygons far from the origin keep their digits.
double polygon_area(std::span<const Vec2> vertices);

// Centroid of the polygon's area. Throws std::invalid_argument for fewer than 3 vertices or a
// zero area.
Vec2 polygon_centroid(std::span<const Vec2> vertices);

// Moment of inertia about the centroid of a uniform plate of areal density `density` (kg/m^2).
// Positive whatever the orientation of the vertices. Same argument checks as the centroid.
double polygon_inertia(std::span<const Vec2> vertices, double density);

// Moment of inertia of a regular n-gon of mass m and circumradius R about its centre:
// J = m R^2 (1 + 2 cos^2(pi/n)) / 6 (docs/physics.md).
double regular_polygon_inertia(int sides, double circumradius, double mass);

// The polygon `local` (body coordinates) placed at `centre` and turned by the angle whose cosine
// and sine are c and s: out[k] = centre + rotate(local[k], c, s), to the bit (in SSE2 lanes:
// -s y added is s y subtracted, exactly). The vertex update of every step.
void place_polygon(const Vec2* local, std::uint32_t count, Vec2 centre, double c, double s,
                   Vec2* out);

// True if the vertices form a strictly convex polygon in counter-clockwise order
// (no three consecutive vertices collinear, no repeated vertex).
bool is_convex_ccw(std::span<const Vec2> vertices);

}  // namespace edwards
