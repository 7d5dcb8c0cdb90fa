#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/experiment/tap_record.h"

namespace edwards {

// A checkpoint as a store keeps it: the tap after which it was taken and its blob
// (experiment/checkpoint).
struct StoredCheckpoint {
  std::int32_t tap = 0;
  std::string blob;
};

// Where one run keeps its taps and checkpoints: the run file of `edwards run --out` and
// `edwards task`, a job of the server's store. A Run (experiment/run.h) starts and resumes
// through it, so every driver resumes by the same rule.
class RunStore : public TapSink {
 public:
  // Every stored checkpoint, newest first.
  virtual std::vector<StoredCheckpoint> checkpoints() const = 0;
  // How many taps are stored (taps 1..n).
  virtual std::int32_t taps_stored() const = 0;
  // Deletes the taps and checkpoints after `tap`: a run resumed from the checkpoint of `tap`
  // measures them again.
  virtual void truncate_taps_after(std::int32_t tap) = 0;
};

}  // namespace edwards
