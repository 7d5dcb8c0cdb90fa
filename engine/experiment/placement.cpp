#include "engine/experiment/placement.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace edwards {

std::vector<BodySpec> place_grains(const Scene& scene, Random& random) {
  std::vector<BodySpec> grains;
  for (const GrainGroup& g : scene.grains) {
    for (int k = 0; k < g.count; ++k) {
      BodySpec b;
      b.sides = g.sides;
      b.circumradius = g.circumradius;
      grains.push_back(b);
    }
  }
  if (grains.empty()) return grains;
  if (!scene.box) throw SceneError("grains", "placed grains need a box with a floor");
  // Mix the sizes: Fisher-Yates with our own uniform integers.
  for (std::size_t k = grains.size() - 1; k > 0; --k) {
    std::swap(grains[k], grains[random.below(k + 1)]);
  }
  double r_max = 0.0;
  for (const BodySpec& b : grains) r_max = std::max(r_max, b.circumradius);
  const double pitch = 2.1 * r_max;
  const double jitter = 0.5 * (pitch - 2.0 * r_max);
  const double row_height = pitch * std::sqrt(3.0) / 2.0;
  const double width = scene.box->width;
  const double first_x = r_max + jitter;
  const double last_x = width - r_max - jitter;
  if (last_x < first_x) {
    throw SceneError("box.width", "the box is narrower than one grain");
  }
  double floor_y = 0.0;
  for (const BodySpec& b : scene.bodies) floor_y = std::max(floor_y, b.position.y + b.circumradius);
  double y = floor_y + r_max + jitter;
  std::size_t placed = 0;
  for (int row = 0; placed < grains.size(); ++row, y += row_height) {
    const double offset = (row % 2 == 1) ? 0.5 * pitch : 0.0;
    for (double x = first_x + offset; x <= last_x + 1e-12 && placed < grains.size(); x += pitch) {
      BodySpec& b = grains[placed++];
      // A uniform point in the jitter disc keeps neighbouring circumcircles apart.
      const double rho = jitter * std::sqrt(random.uniform());
      const double phi = 2.0 * std::numbers::pi * random.uniform();
      b.position = Vec2{x + rho * std::cos(phi), y + rho * std::sin(phi)};
      b.angle = 2.0 * std::numbers::pi * random.uniform();
    }
  }
  const double top = y - row_height + r_max + jitter;
  const double limit = scene.box->height ? *scene.box->height : scene.box->wall_height;
  if (top > limit) {
    std::ostringstream m;
    m << "the " << grains.size()
      << " grains do not fit in the box: their loose placement reaches y = " << top
      << " m, above the " << (scene.box->height ? "lid" : "side walls") << " at " << limit << " m";
    throw SceneError("grains", m.str());
  }
  return grains;
}

}  // namespace edwards
