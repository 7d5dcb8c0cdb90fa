#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <vector>

namespace edwards {

// A sweep file (docs/cluster.md, the sweep file):
//   {"base": SCENE, "sweep": {"protocol.pulse_accel": [6, 8, 10], ...}}
// one scene per value; several keys give their Cartesian product (keys in sorted order, the
// last varying fastest).
bool is_sweep(const nlohmann::json& j);

// Most scenes one sweep file may expand into.
inline constexpr std::size_t kMaxSweepScenes = 10000;

// The scenes of a sweep file, each the base with the swept values set (a dotted key names a
// member of nested objects; its parents must exist) and "name" = base name followed by
// "-LEAF=VALUE" for each key, e.g. "negative-g-480-pulse_accel=6". Throws SceneError naming
// "base", "sweep" or "sweep.KEY". The scenes are not validated here: parse_scene does that.
std::vector<nlohmann::json> expand_sweep(const nlohmann::json& sweep_file);

// The scenes of a sweep file, or a scene file as the sweep of one scene (itself): what the
// tasks of a cluster job array run, point i by task i.
std::vector<nlohmann::json> sweep_points(const nlohmann::json& file);

}  // namespace edwards
