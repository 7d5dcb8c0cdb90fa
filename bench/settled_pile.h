#pragma once
// Settled piles shared by the pile benchmarks: a scene stepped once from its placement, then
// cached as a checkpoint in the build directory so later runs start at once. The paper pile
// (1184 decagons) settles for 3 s of pouring at 5e-5 s, Verlet; EDWARDS_BENCH_SETTLE_STEPS
// changes that (and the cache name).

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "engine/experiment/build_world.h"
#include "engine/experiment/checkpoint.h"
#include "engine/experiment/scene.h"

namespace edwards::bench {

inline Scene paper_pile_scene() {
  // Parsed here, not with load_scene_file: that reads any file into a 16 MiB buffer, which
  // would be the peak RSS of every small pile in bench/scaling.cpp.
  std::ifstream in(std::string(EDWARDS_SOURCE_DIR) + "/scenes/paper-pile-settle.json");
  Scene s = parse_scene(nlohmann::json::parse(in));
  s.integrator = IntegratorKind::kVerlet;
  s.time_step = 5e-5;
  return s;
}

// The world of `scene` after `steps` steps, from the cache file `name` in the build directory
// if it holds one. The name must change whenever the scene or the step count does (not the
// thread count: it changes no result).
inline std::unique_ptr<World> settled_world(const Scene& scene, long steps,
                                            const std::string& name) {
  const std::string cache = std::string(EDWARDS_BINARY_DIR) + "/" + name;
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
  // Large piles settle for minutes: say how far it got.
  const bool report = static_cast<double>(steps) * world->body_count() > 1e9;
  for (long k = 0; k < steps; ++k) {
    world->step(scene.gravity);
    if (report && (k + 1) % (steps / 20 > 0 ? steps / 20 : 1) == 0) {
      std::fprintf(stderr, "settling %s: %ld of %ld steps\n", name.c_str(), k + 1, steps);
    }
  }
  Checkpoint c;
  c.world = world->snapshot();
  std::ofstream(cache, std::ios::binary) << encode_checkpoint(c);
  return world;
}

// Threads only change the speed: the state is the same for every count.
inline std::unique_ptr<World> settled_paper_pile(int threads = 1) {
  const char* v = std::getenv("EDWARDS_BENCH_SETTLE_STEPS");
  const long steps = v != nullptr ? std::atol(v) : 60000;
  Scene scene = paper_pile_scene();
  scene.threads = threads;
  return settled_world(scene, steps, "bench_pile_settled_" + std::to_string(steps) + ".ckpt");
}

}  // namespace edwards::bench
