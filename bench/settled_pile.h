#pragma once
// The settled 1184-decagon paper pile shared by the pile benchmarks: settled once (3 s of
// pouring at 5e-5 s, Verlet), then cached as a checkpoint in the build directory so later
// runs start at once. EDWARDS_BENCH_SETTLE_STEPS changes the settling (and the cache name).

#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "engine/experiment/build_world.h"
#include "engine/experiment/checkpoint.h"
#include "engine/experiment/scene.h"

namespace edwards::bench {

inline Scene paper_pile_scene() {
  Scene s = load_scene_file(std::string(EDWARDS_SOURCE_DIR) + "/scenes/paper-pile-settle.json");
  s.integrator = IntegratorKind::kVerlet;
  s.time_step = 5e-5;
  return s;
}

// Threads only change the speed: the state is the same for every count.
inline std::unique_ptr<World> settled_paper_pile(int threads = 1) {
  const char* v = std::getenv("EDWARDS_BENCH_SETTLE_STEPS");
  const long steps = v != nullptr ? std::atol(v) : 60000;
  const std::string cache =
      std::string(EDWARDS_BINARY_DIR) + "/bench_pile_settled_" + std::to_string(steps) + ".ckpt";
  Scene scene = paper_pile_scene();
  scene.threads = threads;
  auto world = std::make_unique<World>(build_world(scene));
  std::ifstream in(cache, std::ios::binary);
  if (in) {
    std::ostringstream blob;
    blob << in.rdbuf();
    try {
      world->restore(decode_checkpoint(blob.str()).world);
      return world;
    } catch (const std::exception&) {
      // A stale cache (format change): settle again below.
      world = std::make_unique<World>(build_world(scene));
    }
  }
  for (long k = 0; k < steps; ++k) world->step(scene.gravity);
  Checkpoint c;
  c.world = world->snapshot();
  std::ofstream(cache, std::ios::binary) << encode_checkpoint(c);
  return world;
}

}  // namespace edwards::bench
