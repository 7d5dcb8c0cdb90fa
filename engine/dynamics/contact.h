#pragma once

#include <array>

#include "engine/dynamics/broad_phase.h"
#include "engine/dynamics/contact_law.h"
#include "engine/geometry/overlap.h"
#include "engine/geometry/vec2.h"

namespace edwards {

// One candidate pair of the broad phase: what persists from step to step (and is carried over
// when the candidate list is rebuilt). Hot: the contact pass reads all of it every step, so it
// is kept to one cache line; the step's results go to ContactOutput and ContactLoad.
struct ContactRecord {
  BodyPair pair;
  PairCoefficients coefficients;  // of the pair, set when the record is made
  double max_overlap_area = 0.0;  // deeper stops the run (max_overlap_fraction of the smaller)
  ContactHistory history;         // the tangential spring, while touching
  OverlapCache cache;             // the narrow phase's warm start
  bool touching = false;
};
static_assert(sizeof(ContactRecord) == 64, "one cache line: the contact pass reads it every step");

// What the last force evaluation found at a touching contact, for measurements and snapshots
// (stress, VTK): written by the contact pass, never read by the step itself.
struct ContactOutput {
  double overlap_area = 0.0;
  Vec2 point;   // contact point s, midpoint of c1 c2
  Vec2 normal;  // unit, from i to j
  ContactForce force;
};

// The load of one contact on one of its bodies, with the sign for that body already applied:
// the force sums only add (entry 2 c is on body i, 2 c + 1 on body j; zero when not touching).
struct ContactLoad {
  double fx = 0.0;
  double fy = 0.0;
  double torque = 0.0;
};

}  // namespace edwards
