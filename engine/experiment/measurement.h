#pragma once

#include <array>

#include "engine/dynamics/world.h"
#include "engine/experiment/scene.h"
#include "engine/experiment/tap_record.h"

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

// Extensive stress (Love-Weber, docs/physics.md): S_ij = sum over grains p whose centroid lies in
// the square of sum over their contacts c of (s_c - x_p)_i f^c_j, f^c the force on p, from the
// contacts of the last force evaluation. {sxx, sxy, syx, syy} in N m; compression gives
// negative diagonal components.
std::array<double, 4> measure_stress(const World& world, const TestVolume& square);

// Cumulative counts of small and large grains below heights 0, d, 2d, ... up to the top of the
// pile (d the largest grain diameter). Small: circumradius below the mean of the smallest and
// largest circumradius present.
SegregationProfile measure_segregation(const World& world);

}  // namespace edwards
