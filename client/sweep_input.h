#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace edwards::cli {

// A sweep file as `edwards emit` and `edwards task` read it: a sweep, or a scene file (a sweep
// of one). Point i is the scene of task i.
struct SweepInput {
  std::string path;
  nlohmann::json file;                 // as read
  std::string base_name;               // the name of the sweep's base scene (or the scene's)
  std::vector<nlohmann::json> points;  // sweep_points(file)
};

// Reads the file and checks every point as a tapping scene (parse_scene; protocol "none" records
// no taps). Throws SceneError naming the key and, in the message, the point.
SweepInput read_sweep(const std::string& path);

}  // namespace edwards::cli
