#pragma once

#include <cstdint>
#include <string>

namespace edwards {

struct Scene;

// What a store or a report needs of a scene besides running it: taken once (the server stores
// them as job columns at submit, merge and import; `edwards expand --facts` prints them), so
// that reading a job or a point never parses its scene again, and the test square's area has
// one rule (test_volume_of).
struct SceneFacts {
  std::string protocol;     // protocol_kind_name: "none", "negative_g" or "rotating_g"
  double test_area = 0.0;   // A_t in m²: the test square's (test_volume_of), for V_g
  std::int32_t grains = 0;  // total_grain_count
};
SceneFacts scene_facts(const Scene& scene);

}  // namespace edwards
