#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "engine/dynamics/world.h"

namespace edwards {

// The complete state of a tapping run: the world (every Gear derivative,
// the contact springs, the clock) and how far the experiment got.
struct Checkpoint {
  World::Snapshot world;
  std::int32_t taps_done = 0;
  bool prepared = false;  // pouring and settling before the first tap is over
  // Once prepared: whether the preparation ended at rest (false: at protocol.preparation_time).
  // Unknown (empty) in checkpoints of format 2, which did not record it.
  std::optional<bool> prepared_at_rest;
  // The protocol clock: steps since the current tap (or the preparation) began. Zero at a tap
  // boundary; a checkpoint taken on a signal may fall inside a tap.
  std::int64_t phase_step = 0;
  // phi at the last rest check of the current relaxation (NaN when there was none).
  double last_check_phi = 0.0;
};

// Binary, versioned, with a checksum: doubles are stored bit for bit, so a resumed run goes on
// exactly as the uninterrupted one would. Writes format 3.
std::string encode_checkpoint(const Checkpoint& checkpoint);
// Reads formats 2 and 3 (2 held the state of a random generator the run never drew from: it is
// skipped). Throws std::invalid_argument for a damaged or foreign blob.
Checkpoint decode_checkpoint(const std::string& blob);

}  // namespace edwards
