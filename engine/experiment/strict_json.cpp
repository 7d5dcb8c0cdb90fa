#include "engine/experiment/strict_json.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <utility>

namespace edwards::strict_json {

std::string child_path(const std::string& parent, std::string_view key) {
  if (parent.empty()) return std::string(key);
  return parent + "." + std::string(key);
}

std::string element_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

std::string describe(const json& value) {
  if (value.is_number_float() && !std::isfinite(value.get<double>())) {
    const double d = value.get<double>();
    if (std::isnan(d)) return "nan";
    return d > 0 ? "inf" : "-inf";
  }
  std::string text = value.dump();
  constexpr std::size_t kMaxLength = 60;
  if (text.size() > kMaxLength) text = text.substr(0, kMaxLength) + "...";
  return text;
}

std::string join(const Keys& names) {
  std::string out;
  for (std::string_view name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

bool contains(const Keys& names, std::string_view name) {
  for (std::string_view n : names) {
    if (n == name) return true;
  }
  return false;
}

[[noreturn]] void fail(const std::string& path, const std::string& message) {
  throw SceneError(path, message);
}

void require_object(const json& value, const std::string& path) {
  if (!value.is_object()) fail(path, "must be an object (got " + describe(value) + ")");
}

void require_array(const json& value, const std::string& path) {
  if (!value.is_array()) fail(path, "must be an array (got " + describe(value) + ")");
}

void reject_unknown_keys(const json& object, const std::string& path, const Keys& allowed) {
  for (const auto& item : object.items()) {
    if (!contains(allowed, item.key())) {
      fail(child_path(path, item.key()), "unknown key; expected one of: " + join(allowed));
    }
  }
}

namespace {

std::string range_text(Range range) {
  switch (range) {
    case Range::kAny:
      return "must be a finite number";
    case Range::kPositive:
      return "must be a finite number > 0";
    case Range::kNonNegative:
      return "must be a finite number >= 0";
  }
  return "must be a finite number";
}

}  // namespace

double to_number(const json& value, const std::string& path, Range range) {
  // bool is not a number in nlohmann::json, so true/false land in the error below.
  bool ok = value.is_number();
  double d = ok ? value.get<double>() : 0.0;
  ok = ok && std::isfinite(d);
  if (ok && range == Range::kPositive) ok = d > 0.0;
  if (ok && range == Range::kNonNegative) ok = d >= 0.0;
  if (!ok) fail(path, range_text(range) + " (got " + describe(value) + ")");
  return d;
}

std::optional<std::int64_t> as_integer(const json& value) {
  if (value.is_number_integer() && !value.is_number_unsigned()) return value.get<std::int64_t>();
  if (value.is_number_unsigned()) {
    const auto u = value.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) return {};
    return static_cast<std::int64_t>(u);
  }
  if (value.is_number_float()) {
    const double d = value.get<double>();
    // 2^63 is exact as a double; anything from there on does not fit.
    constexpr double kLimit = 9223372036854775808.0;
    if (!std::isfinite(d) || d != std::floor(d) || d >= kLimit || d < -kLimit) return {};
    return static_cast<std::int64_t>(d);
  }
  return {};
}

std::int64_t to_integer(const json& value, const std::string& path, std::int64_t min,
                        std::int64_t max) {
  const std::optional<std::int64_t> i = as_integer(value);
  if (!i || *i < min || *i > max) {
    // A limit that only reflects the storage type is named only when it was hit.
    const bool storage_limit = max >= kIntMax;
    std::string message = "must be an integer ";
    message += storage_limit ? ">= " + std::to_string(min)
                             : "in " + std::to_string(min) + ".." + std::to_string(max);
    if (storage_limit && i && *i > max) message += " and <= " + std::to_string(max);
    fail(path, message + " (got " + describe(value) + ")");
  }
  return *i;
}

int to_int(const json& value, const std::string& path, int min, int max) {
  return static_cast<int>(to_integer(value, path, min, max));
}

bool to_bool(const json& value, const std::string& path) {
  if (!value.is_boolean()) fail(path, "must be true or false (got " + describe(value) + ")");
  return value.get<bool>();
}

std::size_t to_choice(const json& value, const std::string& path, const Keys& choices) {
  std::size_t index = 0;
  for (std::string_view choice : choices) {
    if (value.is_string() && value.get_ref<const std::string&>() == choice) return index;
    ++index;
  }
  fail(path, "must be one of " + join(choices) + " (got " + describe(value) + ")");
}

Object::Object(const json& value, std::string path) : value_(value), path_(std::move(path)) {
  require_object(value_, path_);
}

const json& Object::at(std::string_view key) const {
  if (!has(key)) fail(path(key), "missing required key");
  return value_.at(key);
}

double Object::number(std::string_view key, Range range) const {
  return to_number(at(key), path(key), range);
}

double Object::number(std::string_view key, Range range, double fallback) const {
  return has(key) ? number(key, range) : fallback;
}

int Object::integer(std::string_view key, int min, int max) const {
  return to_int(at(key), path(key), min, max);
}

int Object::integer(std::string_view key, int min, int max, int fallback) const {
  return has(key) ? integer(key, min, max) : fallback;
}

bool Object::boolean(std::string_view key, bool fallback) const {
  return has(key) ? to_bool(at(key), path(key)) : fallback;
}

namespace {

std::string read_file_text(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    fail("", "cannot open scene file " + path + ": is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("", "cannot open scene file " + path + ": " + std::strerror(errno));
  // Read one byte past the limit instead of trusting the size: pipes have none.
  std::string text;
  text.resize(kMaxFileBytes + 1);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) fail("", "cannot read scene file " + path + ": " + std::strerror(errno));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxFileBytes) {
    fail("", path + ": scene file larger than 16 MiB refused");
  }
  return text;
}

// nlohmann's messages start with "[json.exception.parse_error.101] "; the tag means nothing
// to a user.
std::string without_exception_tag(const std::string& what) {
  const std::size_t end = what.find("] ");
  return end == std::string::npos ? what : what.substr(end + 2);
}

// nlohmann keeps only the last of repeated keys; a strict reader must not drop one silently.
json parse_without_duplicate_keys(const std::string& text, const std::string& path) {
  std::vector<std::set<std::string>> open_objects;
  const json::parser_callback_t check = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) open_objects.emplace_back();
    if (event == json::parse_event_t::object_end) open_objects.pop_back();
    if (event == json::parse_event_t::key) {
      const std::string& key = parsed.get_ref<const std::string&>();
      if (!open_objects.back().insert(key).second) {
        fail("", path + ": duplicate key \"" + key + "\" in one object");
      }
    }
    return true;
  };
  return json::parse(text, check);
}

}  // namespace

json load_json_file(const std::string& path) {
  const std::string text = read_file_text(path);
  try {
    return parse_without_duplicate_keys(text, path);
  } catch (const json::parse_error& e) {
    fail("", path + ": JSON syntax error at byte " + std::to_string(e.byte) + ": " +
                 without_exception_tag(e.what()));
  } catch (const json::exception& e) {
    // E.g. a number beyond the range of a double ("1e400").
    fail("", path + ": " + without_exception_tag(e.what()));
  }
}

}  // namespace edwards::strict_json
