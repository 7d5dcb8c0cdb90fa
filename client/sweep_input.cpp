#include "client/sweep_input.h"

#include "engine/experiment/scene.h"
#include "engine/experiment/sweep.h"

namespace edwards::cli {
namespace {

std::string point_label(std::size_t i, const nlohmann::json& point) {
  const bool named = point.is_object() && point.contains("name") && point["name"].is_string();
  return "sweep point " + std::to_string(i) +
         (named ? " (" + point["name"].get<std::string>() + ")" : "");
}

}  // namespace

SweepInput read_sweep(const std::string& path) {
  SweepInput in;
  in.path = path;
  in.file = strict_json::load_json_file(path);
  in.points = sweep_points(in.file);
  const nlohmann::json& base = is_sweep(in.file) ? in.file["base"] : in.file;
  in.base_name = base.value("name", "scene");
  for (std::size_t i = 0; i < in.points.size(); ++i) {
    Scene scene;
    try {
      scene = parse_scene(in.points[i]);
    } catch (const SceneError& e) {
      // what() is "FIELD: MESSAGE"; the point goes in front of the message.
      const std::string message = std::string(e.what()).substr(e.field().size() + 2);
      throw SceneError(e.field(), point_label(i, in.points[i]) + ": " + message);
    }
    if (scene.protocol.kind == ProtocolKind::kNone) {
      throw SceneError("protocol.kind", point_label(i, in.points[i]) +
                                            ": a task records taps, protocol \"none\" has none");
    }
  }
  return in;
}

}  // namespace edwards::cli
