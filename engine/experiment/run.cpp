#include "engine/experiment/run.h"

#include <utility>

#include "engine/experiment/checkpoint.h"

namespace edwards {

Run::Run(Scene scene, const BuildOptions& options)
    : scene_(std::move(scene)), world_(build_world(scene_, options)), tapping_(scene_, world_) {}

Resumption Run::restore_newest(std::span<const StoredCheckpoint> newest_first) {
  Resumption r;
  for (const StoredCheckpoint& c : newest_first) {
    try {
      tapping_.restore(decode_checkpoint(c.blob));
      r.checkpoint_tap = c.tap;
      return r;
    } catch (const std::invalid_argument& e) {
      r.unusable.push_back("tap " + std::to_string(c.tap) + ": " + e.what());
    }
  }
  return r;
}

Resumption Run::resume_from(RunStore& store) {
  const std::vector<StoredCheckpoint> checkpoints = store.checkpoints();
  Resumption r = restore_newest(checkpoints);
  const std::int32_t stored = store.taps_stored();
  if (!r.checkpoint_tap && stored > 0) {
    std::string why = checkpoints.empty()
                          ? "no stored checkpoint"
                          : "no stored checkpoint is usable (" + r.unusable.back() + ")";
    throw ResumeError(why + "; not starting over, which would delete its " +
                      std::to_string(stored) + " taps");
  }
  store.truncate_taps_after(tapping_.taps_done());
  return r;
}

nlohmann::json scene_with_more_taps(const nlohmann::json& source, std::int32_t taps) {
  const Scene stored = parse_scene(source);
  if (stored.protocol.kind == ProtocolKind::kNone) {
    throw SceneError("protocol.kind", "the run has no tapping protocol, so no taps to add");
  }
  if (taps <= stored.protocol.taps) {
    throw SceneError("protocol.taps", std::to_string(taps) + " is not more than the run's " +
                                          std::to_string(stored.protocol.taps) +
                                          " taps (a run is only ever extended)");
  }
  nlohmann::json extended = source;
  extended["protocol"]["taps"] = taps;
  parse_scene(extended);  // the raised count must be a valid scene too
  return extended;
}

}  // namespace edwards
