#include "engine/geometry/box_clip.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/geometry/polygon.h"

namespace edwards {
namespace {

// Each of the four sides adds at most one vertex to a convex polygon.
constexpr int kBoxClipCapacity = kMaxPolygonVertices + 4;

struct Buffer {
  std::array<Vec2, kBoxClipCapacity> v;
  int count = 0;
};

// Keeps the part of `in` where sign * (coordinate axis of the point - bound) >= 0. The new
// vertices get the bound exactly as that coordinate, so edges along the box stay straight.
void clip_axis(const Buffer& in, int axis, double bound, double sign, Buffer& out) {
  auto coord = [axis](Vec2 v) { return axis == 0 ? v.x : v.y; };
  out.count = 0;
  for (int i = 0; i < in.count; ++i) {
    const Vec2 a = in.v[i];
    const Vec2 b = in.v[i + 1 == in.count ? 0 : i + 1];
    const double da = sign * (coord(a) - bound);
    const double db = sign * (coord(b) - bound);
    if (da >= 0.0) out.v[out.count++] = a;
    if ((da > 0.0 && db < 0.0) || (da < 0.0 && db > 0.0)) {
      Vec2 x = a + (da / (da - db)) * (b - a);
      (axis == 0 ? x.x : x.y) = bound;
      out.v[out.count++] = x;
    }
  }
}

}  // namespace

double area_inside_box(std::span<const Vec2> polygon, Vec2 lower_left, Vec2 upper_right) {
  if (!std::isfinite(lower_left.x) || !std::isfinite(lower_left.y) ||
      !std::isfinite(upper_right.x) || !std::isfinite(upper_right.y) ||
      upper_right.x < lower_left.x || upper_right.y < lower_left.y) {
    throw std::invalid_argument(
        "area_inside_box: need finite corners with lower_left <= upper_right");
  }
  if (polygon.size() > static_cast<std::size_t>(kMaxPolygonVertices)) {
    throw std::invalid_argument("area_inside_box: polygon has " + std::to_string(polygon.size()) +
                                " vertices, at most " + std::to_string(kMaxPolygonVertices));
  }
  if (polygon.size() < 3) return 0.0;
  // Work relative to the polygon's first vertex so that a small grain far from the origin
  // keeps its digits.
  const Vec2 origin = polygon[0];
  const Vec2 lo = lower_left - origin;
  const Vec2 hi = upper_right - origin;
  Buffer a;
  Buffer b;
  for (const Vec2 v : polygon) a.v[a.count++] = v - origin;
  clip_axis(a, 0, lo.x, 1.0, b);
  clip_axis(b, 0, hi.x, -1.0, a);
  clip_axis(a, 1, lo.y, 1.0, b);
  clip_axis(b, 1, hi.y, -1.0, a);
  if (a.count < 3) return 0.0;
  double twice_area = 0.0;
  for (int i = 1; i + 1 < a.count; ++i) {
    twice_area += cross(a.v[i] - a.v[0], a.v[i + 1] - a.v[0]);
  }
  return std::max(0.0, 0.5 * twice_area);
}

}  // namespace edwards
