#include "engine/experiment/sweep.h"

#include <string>

#include "engine/experiment/scene.h"
#include "engine/experiment/strict_json.h"

namespace edwards {
namespace {

using nlohmann::json;
using strict_json::fail;

std::vector<std::string> split_path(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (parts.back().empty()) fail("sweep." + key, "empty segment in the key");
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
      fail("sweep." + key, "base has no object '" + parts[i] + "' on this path");
    }
    node = &(*node)[parts[i]];
  }
  return (*node)[parts.back()];
}

std::string value_text(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

}  // namespace

bool is_sweep(const json& j) { return j.is_object() && j.contains("base") && j.contains("sweep"); }

std::vector<json> expand_sweep(const json& sweep_file) {
  // Read by the scene's strict reader: the same checks and messages, paths from the root.
  const strict_json::Object file(sweep_file, "");
  file.allow_only({"base", "sweep"});
  const json& base = strict_json::Object(file.at("base"), "base").json_value();
  const json& sweep = strict_json::Object(file.at("sweep"), "sweep").json_value();
  if (sweep.empty()) fail("sweep", "must be an object of KEY: [values], not empty");
  std::size_t total = 1;
  for (const auto& [key, values] : sweep.items()) {
    strict_json::require_array(values, "sweep." + key);
    if (values.empty()) fail("sweep." + key, "must be a non-empty array of values");
    total *= values.size();
    if (total > kMaxSweepScenes) {
      fail("sweep", "more than " + std::to_string(kMaxSweepScenes) + " scenes");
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
