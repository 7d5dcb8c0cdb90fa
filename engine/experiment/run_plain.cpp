#include "engine/experiment/run_plain.h"

#include <cmath>

namespace edwards {

bool run_plain(const Scene& scene, World& world, const PlainRunOptions& options) {
  const auto steps =
      static_cast<std::uint64_t>(std::llround(scene.protocol.duration / scene.time_step));
  const auto trace_every =
      static_cast<std::uint64_t>(options.trace_every > 0 ? options.trace_every : 1);
  const auto progress_every =
      static_cast<std::uint64_t>(options.progress_every > 0 ? options.progress_every : 1000);
  if (options.trace != nullptr) options.trace->write(world);
  for (std::uint64_t s = 1; s <= steps; ++s) {
    if (options.stop != nullptr && options.stop->load(std::memory_order_relaxed)) return false;
    world.step(scene.gravity);
    if (options.trace != nullptr && (s % trace_every == 0 || s == steps))
      options.trace->write(world);
    if (options.progress && (s % progress_every == 0 || s == steps)) options.progress(world);
  }
  return true;
}

}  // namespace edwards
