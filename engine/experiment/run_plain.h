#pragma once

#include <atomic>
#include <functional>

#include "engine/dynamics/world.h"
#include "engine/experiment/scene.h"
#include "engine/experiment/trace.h"

namespace edwards {

struct PlainRunOptions {
  TraceWriter* trace = nullptr;  // written at t = 0, every `trace_every` steps and at the end
  int trace_every = 100;
  // Called about every `progress_every` steps with the world.
  std::function<void(const World&)> progress;
  int progress_every = 1000;
  const std::atomic<bool>* stop = nullptr;  // set from a signal handler: stop at the next step
};

// Protocol "none": integrates the scene for protocol.duration under its constant gravity.
// Returns false if stopped early through `stop`.
bool run_plain(const Scene& scene, World& world, const PlainRunOptions& options);

}  // namespace edwards
