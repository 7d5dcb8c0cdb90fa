#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/experiment/scene_error.h"

// A strict reader of JSON input (scene and sweep files): every value is checked for its type
// and range, unknown keys are errors, and every error is a SceneError naming the value by its
// JSON path ("protocol.pulse_accel", "grains[1].circumradius").
namespace edwards::strict_json {

using json = nlohmann::json;
using Keys = std::vector<std::string_view>;

inline constexpr int kIntMax = std::numeric_limits<int>::max();

// Largest scene or sweep file read.
inline constexpr std::size_t kMaxFileBytes = std::size_t{16} << 20;

// "parent.key" (just "key" at the root) and "parent[index]".
std::string child_path(const std::string& parent, std::string_view key);
std::string element_path(const std::string& parent, std::size_t index);
// The offending value for a message; long values are cut so a huge array stays readable.
std::string describe(const json& value);
std::string join(const Keys& names);
bool contains(const Keys& names, std::string_view name);

[[noreturn]] void fail(const std::string& path, const std::string& message);
void require_object(const json& value, const std::string& path);
void require_array(const json& value, const std::string& path);
void reject_unknown_keys(const json& object, const std::string& path, const Keys& allowed);

enum class Range { kAny, kPositive, kNonNegative };
double to_number(const json& value, const std::string& path, Range range);
// An integer, also accepted as an integral float (3.0) since many tools write numbers so.
std::optional<std::int64_t> as_integer(const json& value);
std::int64_t to_integer(const json& value, const std::string& path, std::int64_t min,
                        std::int64_t max);
int to_int(const json& value, const std::string& path, int min, int max);
bool to_bool(const json& value, const std::string& path);
// Index of the value in `choices`.
std::size_t to_choice(const json& value, const std::string& path, const Keys& choices);

// An object of the input with its JSON path, for reading its members by key.
class Object {
 public:
  Object(const json& value, std::string path);

  const std::string& path() const { return path_; }
  std::string path(std::string_view key) const { return child_path(path_, key); }

  bool has(std::string_view key) const { return value_.contains(key); }
  // Present and not null: for keys where null means "absent".
  bool has_value(std::string_view key) const { return has(key) && !value_.at(key).is_null(); }
  // The value of a required key.
  const json& at(std::string_view key) const;

  double number(std::string_view key, Range range) const;
  double number(std::string_view key, Range range, double fallback) const;
  int integer(std::string_view key, int min, int max) const;
  int integer(std::string_view key, int min, int max, int fallback) const;
  bool boolean(std::string_view key, bool fallback) const;
  void allow_only(const Keys& keys) const { reject_unknown_keys(value_, path_, keys); }

  const json& json_value() const { return value_; }

 private:
  const json& value_;
  std::string path_;
};

// Reads a JSON file strictly: at most kMaxFileBytes, no key twice in one object (nlohmann
// would keep the last silently); syntax errors name the byte. Throws SceneError with field "".
json load_json_file(const std::string& path);

}  // namespace edwards::strict_json
