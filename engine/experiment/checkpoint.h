#pragma once

#include <cstdint>
#include <string>

#include "engine/dynamics/world.h"

namespace edwards {

// The complete state of a tapping run: the world (every Gear derivative,
// the contact springs, the clock), how far the experiment got, and the random generator.
struct Checkpoint {
  World::Snapshot world;
  std::int32_t taps_done = 0;
  bool prepared = false;  // pouring and settling before the first tap is over
  // The protocol clock: steps since the current tap (or the preparation) began. Zero at a tap
  // boundary; a checkpoint taken on a signal may fall inside a tap.
  std::int64_t phase_step = 0;
  // phi at the last rest check of the current relaxation (NaN when there was none).
  double last_check_phi = 0.0;
  std::string random_state;
};

// Binary, versioned, with a checksum: doubles are stored bit for bit, so a resumed run goes on
// exactly as the uninterrupted one would.
std::string encode_checkpoint(const Checkpoint& checkpoint);
// Throws std::invalid_argument for a damaged or foreign blob.
Checkpoint decode_checkpoint(const std::string& blob);

}  // namespace edwards
