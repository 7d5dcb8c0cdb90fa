#include "engine/experiment/measurement.h"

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

}  // namespace edwards
