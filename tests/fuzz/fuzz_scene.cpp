// libFuzzer target: any bytes as a scene or sweep file. The contract under test: every input
// error of the scene parser and the sweep expansion is a SceneError (naming a field), never
// a crash, another exception, or undefined behaviour (built with ASan and UBSan).
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string_view>

#include "engine/experiment/scene.h"
#include "engine/experiment/sweep.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return 0;  // not JSON: the JSON library's business
  try {
    if (edwards::is_sweep(j)) {
      for (const nlohmann::json& scene : edwards::expand_sweep(j)) edwards::parse_scene(scene);
    } else {
      edwards::parse_scene(j);
    }
  } catch (const edwards::SceneError&) {
    // refused, naming the field: fine
  }
  return 0;
}
