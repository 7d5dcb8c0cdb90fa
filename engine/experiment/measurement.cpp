#include "engine/experiment/measurement.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/geometry/box_clip.h"

namespace edwards {

VolumeFraction measure_volume_fraction(const World& world, const TestVolume& square) {
  const Vec2 lo{square.x, square.y};
  const Vec2 hi{square.x + square.size, square.y + square.size};
  const Vec2 mid_lo{square.x + 0.5 * square.size, square.y};
  const Vec2 mid_hi{square.x + 0.5 * square.size, square.y + square.size};
  double left = 0.0;
  double right = 0.0;
  std::vector<Vec2> v;
  for (int i = 0; i < world.body_count(); ++i) {
    const Vec2 c = world.position(i);
    const double r = world.shape(i).circumradius;
    if (c.x + r < lo.x || c.x - r > hi.x || c.y + r < lo.y || c.y - r > hi.y) continue;
    world.body_vertices(i, v);
    left += area_inside_box(v, lo, mid_hi);
    right += area_inside_box(v, mid_lo, hi);
  }
  const double half_area = 0.5 * square.size * square.size;
  return VolumeFraction{(left + right) / (2.0 * half_area), left / half_area, right / half_area};
}

std::array<double, 4> measure_stress(const World& world, const TestVolume& square) {
  const auto n = static_cast<std::uint32_t>(world.body_count());
  auto inside = [&](std::uint32_t b) {
    const Vec2 x = world.position(static_cast<int>(b));
    return x.x >= square.x && x.x <= square.x + square.size && x.y >= square.y &&
           x.y <= square.y + square.size;
  };
  std::array<double, 4> s{0.0, 0.0, 0.0, 0.0};
  auto add = [&](std::uint32_t body, Vec2 point, Vec2 force) {
    const Vec2 branch = point - world.position(static_cast<int>(body));
    s[0] += branch.x * force.x;
    s[1] += branch.x * force.y;
    s[2] += branch.y * force.x;
    s[3] += branch.y * force.y;
  };
  for (std::size_t k = 0; k < world.contacts().size(); ++k) {
    const ContactRecord& c = world.contacts()[k];
    const ContactOutput& o = world.contact_outputs()[k];
    if (!c.touching) continue;
    const Vec2 on_i = -o.force.normal * o.normal - o.force.tangential * perp(o.normal);
    if (inside(c.pair.i)) add(c.pair.i, o.point, on_i);
    if (c.pair.j < n && inside(c.pair.j)) add(c.pair.j, o.point, -on_i);
  }
  return s;
}

SegregationProfile measure_segregation(const World& world) {
  SegregationProfile p;
  const int n = world.body_count();
  if (n == 0) return p;
  double r_min = world.shape(0).circumradius;
  double r_max = r_min;
  double top = 0.0;
  for (int i = 0; i < n; ++i) {
    r_min = std::min(r_min, world.shape(i).circumradius);
    r_max = std::max(r_max, world.shape(i).circumradius);
    top = std::max(top, world.position(i).y + world.shape(i).circumradius);
  }
  const double split = 0.5 * (r_min + r_max);
  const double step = 2.0 * r_max;
  const int bins = static_cast<int>(std::ceil(top / step));
  p.heights.resize(static_cast<std::size_t>(bins) + 1);
  std::vector<std::int32_t> small(p.heights.size(), 0);
  std::vector<std::int32_t> large(p.heights.size(), 0);
  for (int i = 0; i < n; ++i) {
    const double y = world.position(i).y;
    // First height at or above y: the grain counts below it and every greater height.
    const auto k = static_cast<std::size_t>(std::clamp(std::ceil(y / step), 0.0, double(bins)));
    (world.shape(i).circumradius < split ? small : large)[k] += 1;
  }
  p.small_below.resize(p.heights.size());
  p.large_below.resize(p.heights.size());
  std::int32_t cs = 0;
  std::int32_t cl = 0;
  for (std::size_t k = 0; k < p.heights.size(); ++k) {
    p.heights[k] = step * static_cast<double>(k);
    cs += small[k];
    cl += large[k];
    p.small_below[k] = cs;
    p.large_below[k] = cl;
  }
  return p;
}

}  // namespace edwards
