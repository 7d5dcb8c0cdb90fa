#include "engine/experiment/scene_facts.h"

#include "engine/experiment/build_world.h"
#include "engine/experiment/scene.h"

namespace edwards {

SceneFacts scene_facts(const Scene& scene) {
  SceneFacts f;
  f.protocol = std::string(protocol_kind_name(scene.protocol.kind));
  const TestVolume square = test_volume_of(scene);
  f.test_area = square.size * square.size;
  f.grains = total_grain_count(scene);
  return f;
}

}  // namespace edwards
