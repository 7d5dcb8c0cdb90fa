#include "engine/experiment/sweep.h"

#include <string>

#include "engine/experiment/scene.h"

namespace edwards {
namespace {

using nlohmann::json;

std::vector<std::string> split_path(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (parts.back().empty()) throw SceneError("sweep." + key, "empty segment in the key");
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

// The member the dotted key names, its parents required to be objects of the base.
json& member(json& scene, const std::string& key) {
  const std::vector<std::string> parts = split_path(key);
  json* node = &scene;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!node->is_object() || !node->contains(parts[i]) || !(*node)[parts[i]].is_object()) {
      throw SceneError("sweep." + key, "base has no object '" + parts[i] + "' on this path");
    }
    node = &(*node)[parts[i]];
  }
  return (*node)[parts.back()];
}

std::string value_text(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

}  // namespace

bool is_sweep(const json& j) { return j.is_object() && j.contains("base") && j.contains("sweep"); }

std::vector<json> expand_sweep(const json& sweep_file) {
  if (!sweep_file.is_object()) throw SceneError("", "a sweep file is a JSON object");
  for (const auto& [key, value] : sweep_file.items()) {
    if (key != "base" && key != "sweep") throw SceneError(key, "unknown key in a sweep file");
  }
  if (!sweep_file.contains("base") || !sweep_file["base"].is_object()) {
    throw SceneError("base", "must be a scene object");
  }
  if (!sweep_file.contains("sweep") || !sweep_file["sweep"].is_object() ||
      sweep_file["sweep"].empty()) {
    throw SceneError("sweep", "must be an object of KEY: [values]");
  }
  const json& base = sweep_file["base"];
  const json& sweep = sweep_file["sweep"];
  std::size_t total = 1;
  for (const auto& [key, values] : sweep.items()) {
    if (!values.is_array() || values.empty()) {
      throw SceneError("sweep." + key, "must be a non-empty array of values");
    }
    total *= values.size();
    if (total > kMaxSweepScenes) {
      throw SceneError("sweep", "more than " + std::to_string(kMaxSweepScenes) + " scenes");
    }
  }
  const std::string base_name =
      base.contains("name") && base["name"].is_string() ? base["name"].get<std::string>() : "scene";
  std::vector<std::pair<std::string, const json*>> keys;
  for (auto it = sweep.begin(); it != sweep.end(); ++it) {
    keys.emplace_back(it.key(), &it.value());
  }
  std::vector<json> scenes;
  scenes.reserve(total);
  for (std::size_t index = 0; index < total; ++index) {
    json scene = base;
    std::string name = base_name;
    // Mixed-radix digits of `index`, the last key varying fastest.
    std::size_t rest = index;
    std::vector<std::size_t> digit(keys.size());
    for (std::size_t k = keys.size(); k-- > 0;) {
      digit[k] = rest % keys[k].second->size();
      rest /= keys[k].second->size();
    }
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const json& value = (*keys[k].second)[digit[k]];
      member(scene, keys[k].first) = value;
      name += "-" + split_path(keys[k].first).back() + "=" + value_text(value);
    }
    scene["name"] = name;
    scenes.push_back(std::move(scene));
  }
  return scenes;
}

std::vector<json> sweep_points(const json& file) {
  if (is_sweep(file)) return expand_sweep(file);
  return {file};
}

}  // namespace edwards
