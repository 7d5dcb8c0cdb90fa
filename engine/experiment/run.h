#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/dynamics/world.h"
#include "engine/experiment/build_world.h"
#include "engine/experiment/run_store.h"
#include "engine/experiment/scene.h"
#include "engine/experiment/tapping.h"

namespace edwards {

// A stored run that cannot go on: no usable checkpoint, and taps that starting over would
// delete.
class ResumeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What resuming found.
struct Resumption {
  // The tap of the checkpoint restored, or empty: the run starts from the beginning.
  std::optional<std::int32_t> checkpoint_tap;
  // Newer checkpoints that did not decode or fit, newest first: "tap 20: checksum mismatch".
  std::vector<std::string> unusable;
};

// One tapping run of a scene, as every driver makes it (`edwards run`, `edwards task`, the
// server's workers): the scene, the world built from it once, and the experiment on that world.
// Not movable: the experiment refers to the scene and the world.
class Run {
 public:
  explicit Run(Scene scene, const BuildOptions& options = {});
  Run(const Run&) = delete;
  Run& operator=(const Run&) = delete;

  const Scene& scene() const { return scene_; }
  World& world() { return world_; }
  const World& world() const { return world_; }
  TappingRun& tapping() { return tapping_; }
  const TappingRun& tapping() const { return tapping_; }

  // The resume rule, one for every driver: restore the newest checkpoint that decodes and fits
  // this scene, else the one before it, and so on. Restores nothing when there is none.
  Resumption restore_newest(std::span<const StoredCheckpoint> newest_first);
  // restore_newest from the store's checkpoints; refuses (ResumeError) to start over while
  // the store holds taps, which would be deleted; then deletes the taps after the restored
  // checkpoint (measured again, identically).
  Resumption resume_from(RunStore& store);

 private:
  Scene scene_;
  World world_;
  TappingRun tapping_;
};

// The extension rule (more taps for a stored run): the stored scene with protocol.taps raised to
// `taps`, everything else as stored. A run resumed with it from its last checkpoint goes on
// exactly as if its scene had asked for `taps` from the start (the run's final checkpoint holds
// everything the taps after it need; Run.ExtendedRunEqualsALongerRunFromTheStart), so the
// series keeps growing as one series. Throws SceneError naming protocol.taps when `taps` is not
// above the stored count, or when the stored scene has no tapping protocol.
nlohmann::json scene_with_more_taps(const nlohmann::json& source, std::int32_t taps);

}  // namespace edwards
