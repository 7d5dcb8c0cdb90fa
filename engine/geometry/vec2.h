#pragma once

#include <cmath>

namespace edwards {

// A point or vector in the plane (SI units, metres unless stated).
struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

inline constexpr Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline constexpr Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline constexpr Vec2 operator-(Vec2 a) { return {-a.x, -a.y}; }
inline constexpr Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline constexpr Vec2 operator*(Vec2 a, double s) { return {s * a.x, s * a.y}; }
inline constexpr Vec2& operator+=(Vec2& a, Vec2 b) {
  a.x += b.x;
  a.y += b.y;
  return a;
}
inline constexpr Vec2& operator-=(Vec2& a, Vec2 b) {
  a.x -= b.x;
  a.y -= b.y;
  return a;
}
inline constexpr double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
// z component of the 3D cross product (a, 0) x (b, 0).
inline constexpr double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
// a rotated by +90 degrees (counter-clockwise).
inline constexpr Vec2 perp(Vec2 a) { return {-a.y, a.x}; }
// Plain sqrt, not std::hypot: coordinates here are far from overflow and hypot is 5x slower.
inline double length(Vec2 a) { return std::sqrt(a.x * a.x + a.y * a.y); }
inline constexpr double length_squared(Vec2 a) { return a.x * a.x + a.y * a.y; }
// a rotated by the angle whose cosine and sine are c and s.
inline constexpr Vec2 rotate(Vec2 a, double c, double s) {
  return {c * a.x - s * a.y, s * a.x + c * a.y};
}

}  // namespace edwards
