#include "engine/geometry/polygon.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "engine/geometry/lanes.h"

namespace edwards {
namespace {

void check_regular_arguments(int sides, double circumradius) {
  if (sides < 3) {
    throw std::invalid_argument("regular polygon needs at least 3 sides, got " +
                                std::to_string(sides));
  }
  if (!std::isfinite(circumradius) || circumradius <= 0.0) {
    throw std::invalid_argument("regular polygon needs a finite positive circumradius, got " +
                                std::to_string(circumradius));
  }
}

void check_polygon(std::span<const Vec2> vertices) {
  if (vertices.size() < 3) {
    throw std::invalid_argument("polygon needs at least 3 vertices, got " +
                                std::to_string(vertices.size()));
  }
}

}  // namespace

std::vector<Vec2> regular_polygon(int sides, double circumradius) {
  check_regular_arguments(sides, circumradius);
  std::vector<Vec2> vertices(static_cast<std::size_t>(sides));
  for (int k = 0; k < sides; ++k) {
    const double angle = 2.0 * std::numbers::pi * k / sides;
    vertices[static_cast<std::size_t>(k)] = {circumradius * std::cos(angle),
                                             circumradius * std::sin(angle)};
  }
  return vertices;
}

double polygon_area(std::span<const Vec2> vertices) {
  if (vertices.size() < 3) return 0.0;
  const Vec2 origin = vertices[0];
  double twice_area = 0.0;
  for (std::size_t i = 1; i + 1 < vertices.size(); ++i) {
    twice_area += cross(vertices[i] - origin, vertices[i + 1] - origin);
  }
  return 0.5 * twice_area;
}

Vec2 polygon_centroid(std::span<const Vec2> vertices) {
  check_polygon(vertices);
  // Fan of triangles from vertex 0, in coordinates relative to it.
  const Vec2 origin = vertices[0];
  double twice_area = 0.0;
  Vec2 weighted{0.0, 0.0};
  for (std::size_t i = 1; i + 1 < vertices.size(); ++i) {
    const Vec2 a = vertices[i] - origin;
    const Vec2 b = vertices[i + 1] - origin;
    const double w = cross(a, b);
    twice_area += w;
    weighted += w * (a + b);
  }
  if (twice_area == 0.0) throw std::invalid_argument("polygon centroid: zero area");
  return origin + (1.0 / (3.0 * twice_area)) * weighted;
}

double polygon_inertia(std::span<const Vec2> vertices, double density) {
  const Vec2 c = polygon_centroid(vertices);
  // J = rho/12 sum cross(u_i, u_j) (u_i.u_i + u_i.u_j + u_j.u_j), u relative to the centroid.
  double sum = 0.0;
  double twice_area = 0.0;
  const std::size_t n = vertices.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = vertices[i] - c;
    const Vec2 b = vertices[i + 1 == n ? 0 : i + 1] - c;
    const double w = cross(a, b);
    twice_area += w;
    sum += w * (dot(a, a) + dot(a, b) + dot(b, b));
  }
  const double j = density * sum / 12.0;
  return twice_area < 0.0 ? -j : j;
}

double regular_polygon_inertia(int sides, double circumradius, double mass) {
  check_regular_arguments(sides, circumradius);
  if (!std::isfinite(mass) || mass < 0.0) {
    throw std::invalid_argument("regular polygon inertia needs a finite mass >= 0, got " +
                                std::to_string(mass));
  }
  const double c = std::cos(std::numbers::pi / sides);
  return mass * circumradius * circumradius * (1.0 + 2.0 * c * c) / 6.0;
}

bool is_convex_ccw(std::span<const Vec2> vertices) {
  const std::size_t n = vertices.size();
  if (n < 3) return false;
  // Every turn strictly to the left, and the turns add up to one full turn (a pentagram turns
  // left everywhere but winds twice).
  double turning = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = vertices[i];
    const Vec2 b = vertices[(i + 1) % n];
    const Vec2 c = vertices[(i + 2) % n];
    if (!std::isfinite(a.x) || !std::isfinite(a.y)) return false;
    const Vec2 e1 = b - a;
    const Vec2 e2 = c - b;
    const double turn = cross(e1, e2);
    if (!(turn > 0.0)) return false;
    turning += std::atan2(turn, dot(e1, e2));
  }
  return std::abs(turning - 2.0 * std::numbers::pi) < 1e-6;
}

void place_polygon(const Vec2* local, std::uint32_t count, Vec2 centre, double c, double s,
                   Vec2* out) {
  using namespace lanes;
  const D2 o = load(centre);
  const D2 turn_x = pair(c, s);   // what x contributes: (c x, s x)
  const D2 turn_y = pair(-s, c);  // what y contributes: (-s y, c y)
  for (std::uint32_t k = 0; k < count; ++k) {
    const D2 a = load(local[k]);
    store(o + (turn_x * lows(a, a) + turn_y * highs(a, a)), out[k]);
  }
}

}  // namespace edwards
