#pragma once

#include "engine/dynamics/world.h"
#include "engine/experiment/scene.h"

namespace edwards {

// Volume fraction in a test square: grain area inside the square (each polygon clipped exactly
// by it) over the square's area; also for its left and right halves (paper, section
// "Determination of compactivity...").
struct VolumeFraction {
  double phi = 0.0;
  double phi_left = 0.0;
  double phi_right = 0.0;
};

VolumeFraction measure_volume_fraction(const World& world, const TestVolume& square);

}  // namespace edwards
