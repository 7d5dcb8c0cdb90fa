#include "engine/experiment/scene.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <optional>
#include <set>
#include <string>
#include <string_view>

#include "engine/dynamics/world.h"

namespace edwards {

std::string_view protocol_kind_name(ProtocolKind kind) {
  switch (kind) {
    case ProtocolKind::kNone:
      return "none";
    case ProtocolKind::kNegativeG:
      return "negative_g";
    case ProtocolKind::kRotatingG:
      return "rotating_g";
  }
  return "unknown";
}

std::string_view settle_mode_name(SettleMode mode) {
  switch (mode) {
    case SettleMode::kFixed:
      return "fixed";
    case SettleMode::kAdaptive:
      return "adaptive";
  }
  return "unknown";
}

std::string_view integrator_name(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::kGear6:
      return "gear6";
    case IntegratorKind::kVerlet:
      return "verlet";
  }
  return "unknown";
}

std::string escape_control_characters(std::string_view text) {
  std::string out;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7F) {
      char escaped[5];
      std::snprintf(escaped, sizeof(escaped), "\\x%02X", byte);
      out += escaped;
    } else {
      out += c;
    }
  }
  return out;
}

namespace {

using json = nlohmann::json;
using Names = std::initializer_list<std::string_view>;

constexpr int kIntMax = std::numeric_limits<int>::max();

std::string child_path(const std::string& parent, std::string_view key) {
  if (parent.empty()) return std::string(key);
  return parent + "." + std::string(key);
}

std::string element_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

// The offending value for a message; long values are cut so a huge array stays readable.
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

std::string join(Names names) {
  std::string out;
  for (std::string_view name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

bool contains(Names names, std::string_view name) {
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

void reject_unknown_keys(const json& object, const std::string& path, Names allowed) {
  for (const auto& item : object.items()) {
    if (!contains(allowed, item.key())) {
      fail(child_path(path, item.key()), "unknown key; expected one of: " + join(allowed));
    }
  }
}

enum class Range { kAny, kPositive, kNonNegative };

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

// An integer, also accepted as an integral float (3.0) since many tools write numbers so.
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

// Index of the value in `choices`.
std::size_t to_choice(const json& value, const std::string& path, Names choices) {
  std::size_t index = 0;
  for (std::string_view choice : choices) {
    if (value.is_string() && value.get_ref<const std::string&>() == choice) return index;
    ++index;
  }
  fail(path, "must be one of " + join(choices) + " (got " + describe(value) + ")");
}

// An object of the scene with its JSON path, for reading its members by key.
class Object {
 public:
  Object(const json& value, std::string path) : value_(value), path_(std::move(path)) {
    require_object(value_, path_);
  }

  const std::string& path() const { return path_; }
  std::string path(std::string_view key) const { return child_path(path_, key); }

  bool has(std::string_view key) const { return value_.contains(key); }

  // Present and not null: for keys where null means "absent".
  bool has_value(std::string_view key) const { return has(key) && !value_.at(key).is_null(); }

  const json& at(std::string_view key) const {
    if (!has(key)) fail(path(key), "missing required key");
    return value_.at(key);
  }

  double number(std::string_view key, Range range) const {
    return to_number(at(key), path(key), range);
  }
  double number(std::string_view key, Range range, double fallback) const {
    return has(key) ? number(key, range) : fallback;
  }

  int integer(std::string_view key, int min, int max) const {
    return to_int(at(key), path(key), min, max);
  }
  int integer(std::string_view key, int min, int max, int fallback) const {
    return has(key) ? integer(key, min, max) : fallback;
  }

  bool boolean(std::string_view key, bool fallback) const {
    return has(key) ? to_bool(at(key), path(key)) : fallback;
  }

  void allow_only(Names keys) const { reject_unknown_keys(value_, path_, keys); }

  const json& json_value() const { return value_; }

 private:
  const json& value_;
  std::string path_;
};

constexpr int kMinSides = 3;
constexpr int kMaxSides = 64;

std::string name_from(const Object& scene) {
  if (!scene.has("name")) return "scene";
  const json& value = scene.at("name");
  // An empty name would make unnamed runs and sweep jobs indistinguishable.
  if (!value.is_string() || value.get_ref<const std::string&>().empty()) {
    fail("name", "must be a non-empty string (got " + describe(value) + ")");
  }
  return value.get<std::string>();
}

std::uint64_t seed_from(const Object& scene) {
  if (!scene.has("seed")) return 1;
  const json& value = scene.at("seed");
  if (value.is_number_unsigned()) return value.get<std::uint64_t>();
  if (value.is_number_float()) {
    const double d = value.get<double>();
    constexpr double kLimit = 18446744073709551616.0;  // 2^64, exact as a double
    if (std::isfinite(d) && d == std::floor(d) && d >= 0.0 && d < kLimit) {
      return static_cast<std::uint64_t>(d);
    }
  }
  fail("seed", "must be a non-negative integer (got " + describe(value) + ")");
}

std::optional<BoxSpec> box_from(const Object& scene) {
  if (!scene.has_value("box")) return {};
  const Object box(scene.at("box"), "box");
  box.allow_only({"width", "height", "wall_height", "wall_thickness"});
  BoxSpec spec;
  spec.width = box.number("width", Range::kPositive);
  if (box.has_value("height")) spec.height = box.number("height", Range::kPositive);
  spec.wall_height = box.number("wall_height", Range::kPositive, spec.wall_height);
  spec.wall_thickness = box.number("wall_thickness", Range::kPositive, spec.wall_thickness);
  return spec;
}

// Reads a group's count without narrowing, so an oversized count is reported as the
// too-many-grains error rather than as an int overflow.
std::int64_t group_count(const Object& group) {
  return to_integer(group.at("count"), group.path("count"), 1,
                    std::numeric_limits<std::int64_t>::max());
}

[[noreturn]] void fail_too_many() {
  fail("grains", "total grain count (bodies plus grains) exceeds the limit of " +
                     std::to_string(kMaxSceneGrains));
}

std::vector<GrainGroup> grains_from(const Object& scene, std::size_t body_count) {
  std::vector<GrainGroup> groups;
  if (!scene.has("grains")) return groups;
  const json& array = scene.at("grains");
  require_array(array, "grains");
  auto total = static_cast<std::int64_t>(body_count);
  for (std::size_t i = 0; i < array.size(); ++i) {
    const Object group(array[i], element_path("grains", i));
    group.allow_only({"count", "sides", "circumradius"});
    const std::int64_t count = group_count(group);
    GrainGroup spec;
    spec.sides = group.integer("sides", kMinSides, kMaxSides);
    spec.circumradius = group.number("circumradius", Range::kPositive);
    // Compare before adding so the sum of many large counts cannot overflow.
    if (count > kMaxSceneGrains - total) fail_too_many();
    total += count;
    spec.count = static_cast<int>(count);
    groups.push_back(spec);
  }
  return groups;
}

std::vector<BodySpec> bodies_from(const Object& scene) {
  std::vector<BodySpec> bodies;
  if (!scene.has("bodies")) return bodies;
  const json& array = scene.at("bodies");
  require_array(array, "bodies");
  if (array.size() > static_cast<std::size_t>(kMaxSceneGrains)) {
    fail_too_many();
  }
  for (std::size_t i = 0; i < array.size(); ++i) {
    const Object body(array[i], element_path("bodies", i));
    body.allow_only({"sides", "circumradius", "x", "y", "angle", "vx", "vy", "omega"});
    BodySpec spec;
    spec.sides = body.integer("sides", kMinSides, kMaxSides);
    spec.circumradius = body.number("circumradius", Range::kPositive);
    spec.position = {body.number("x", Range::kAny), body.number("y", Range::kAny)};
    spec.angle = body.number("angle", Range::kAny, 0.0);
    spec.velocity = {body.number("vx", Range::kAny, 0.0), body.number("vy", Range::kAny, 0.0)};
    spec.omega = body.number("omega", Range::kAny, 0.0);
    bodies.push_back(spec);
  }
  return bodies;
}

MaterialSpec material_from(const Object& scene) {
  MaterialSpec spec;
  if (!scene.has("material")) return spec;
  const Object material(scene.at("material"), "material");
  material.allow_only({"young_modulus", "friction", "damping", "density"});
  spec.young_modulus = material.number("young_modulus", Range::kPositive, spec.young_modulus);
  spec.friction = material.number("friction", Range::kNonNegative, spec.friction);
  spec.damping = material.number("damping", Range::kNonNegative, spec.damping);
  spec.density = material.number("density", Range::kPositive, spec.density);
  return spec;
}

IntegratorKind integrator_from(const Object& scene) {
  if (!scene.has("integrator")) return IntegratorKind::kGear6;
  const std::size_t i = to_choice(scene.at("integrator"), "integrator", {"gear6", "verlet"});
  return i == 0 ? IntegratorKind::kGear6 : IntegratorKind::kVerlet;
}

Vec2 gravity_from(const Object& scene) {
  if (!scene.has("gravity")) return {0.0, -9.81};
  const json& value = scene.at("gravity");
  if (!value.is_array() || value.size() != 2) {
    fail("gravity",
         "must be an array of two finite numbers [gx, gy] (got " + describe(value) + ")");
  }
  return {to_number(value[0], "gravity[0]", Range::kAny),
          to_number(value[1], "gravity[1]", Range::kAny)};
}

// Keys each protocol kind takes; a key of another kind is reported as such, not as unknown.
// Namespace-scope lists, since a returned braced list would not outlive the return.
const Names kNoneKeys = {"kind", "duration"};
const Names kNegativeGKeys = {"kind",
                              "pulse_accel",
                              "pulse_duration",
                              "period",
                              "taps",
                              "settle",
                              "rest_window",
                              "rest_speed",
                              "rest_phi_tolerance",
                              "preparation_time",
                              "max_relaxation"};
const Names kRotatingGKeys = {"kind",
                              "omega",
                              "frequency",
                              "rest",
                              "taps",
                              "settle",
                              "rest_window",
                              "rest_speed",
                              "rest_phi_tolerance",
                              "preparation_time",
                              "max_relaxation"};

Names protocol_keys(ProtocolKind kind) {
  switch (kind) {
    case ProtocolKind::kNone:
      return kNoneKeys;
    case ProtocolKind::kNegativeG:
      return kNegativeGKeys;
    case ProtocolKind::kRotatingG:
      return kRotatingGKeys;
  }
  return kNoneKeys;
}

const Names kAllProtocolKeys = {"kind",
                                "duration",
                                "pulse_accel",
                                "pulse_duration",
                                "period",
                                "omega",
                                "frequency",
                                "rest",
                                "taps",
                                "settle",
                                "rest_window",
                                "rest_speed",
                                "rest_phi_tolerance",
                                "preparation_time",
                                "max_relaxation"};

ProtocolKind protocol_kind_from(const Object& protocol) {
  const std::size_t i =
      to_choice(protocol.at("kind"), protocol.path("kind"), {"none", "negative_g", "rotating_g"});
  constexpr ProtocolKind kKinds[] = {ProtocolKind::kNone, ProtocolKind::kNegativeG,
                                     ProtocolKind::kRotatingG};
  return kKinds[i];
}

void check_protocol_keys(const Object& protocol, ProtocolKind kind) {
  const Names allowed = protocol_keys(kind);
  for (const auto& item : protocol.json_value().items()) {
    if (contains(allowed, item.key())) continue;
    const std::string path = protocol.path(item.key());
    if (!contains(kAllProtocolKeys, item.key())) {
      fail(path, "unknown key; expected one of: " + join(allowed));
    }
    fail(path, "not a key of protocol kind " + std::string(protocol_kind_name(kind)));
  }
}

void read_negative_g(const Object& protocol, ProtocolSpec& spec) {
  spec.pulse_accel = protocol.number("pulse_accel", Range::kNonNegative);
  spec.pulse_duration = protocol.number("pulse_duration", Range::kPositive, spec.pulse_duration);
  spec.period = protocol.number("period", Range::kPositive, spec.period);
  if (spec.period <= spec.pulse_duration) {
    // Name the key the user wrote: with a default period, the pulse is the one too long.
    const bool period_given = protocol.has("period");
    if (period_given) {
      fail(protocol.path("period"), "must be > pulse_duration (" + describe(spec.pulse_duration) +
                                        ") (got " + describe(spec.period) + ")");
    }
    fail(protocol.path("pulse_duration"), "must be < period (" + describe(spec.period) + ") (got " +
                                              describe(spec.pulse_duration) + ")");
  }
}

void read_rotating_g(const Object& protocol, ProtocolSpec& spec) {
  const bool has_omega = protocol.has("omega");
  const bool has_frequency = protocol.has("frequency");
  if (has_omega && has_frequency) {
    fail(protocol.path("frequency"), "give omega (rad/s) or frequency (Hz), not both");
  }
  if (has_omega) {
    spec.omega = protocol.number("omega", Range::kPositive);
  } else if (has_frequency) {
    const double f = protocol.number("frequency", Range::kPositive);
    spec.omega = 2.0 * std::numbers::pi * f;
    if (!std::isfinite(spec.omega)) {
      fail(protocol.path("frequency"), "too large (got " + describe(f) + ")");
    }
  } else {
    fail(protocol.path("omega"), "missing required key (or give frequency in Hz)");
  }
  spec.rest = protocol.number("rest", Range::kNonNegative, spec.rest);
}

ProtocolSpec protocol_from(const Object& scene) {
  const Object protocol(scene.at("protocol"), "protocol");
  // Unknown keys first, so a misspelt key is reported even when kind is missing too.
  if (!protocol.has("kind")) {
    protocol.allow_only(kAllProtocolKeys);
  }
  ProtocolSpec spec;
  spec.kind = protocol_kind_from(protocol);
  check_protocol_keys(protocol, spec.kind);
  if (spec.kind == ProtocolKind::kNone) {
    spec.duration = protocol.number("duration", Range::kPositive);
    return spec;
  }
  if (spec.kind == ProtocolKind::kNegativeG) {
    read_negative_g(protocol, spec);
  } else {
    read_rotating_g(protocol, spec);
  }
  spec.taps = protocol.integer("taps", 1, kIntMax);
  if (protocol.has("settle")) {
    const std::size_t i =
        to_choice(protocol.at("settle"), protocol.path("settle"), {"fixed", "adaptive"});
    spec.settle = i == 0 ? SettleMode::kFixed : SettleMode::kAdaptive;
  }
  spec.rest_window = protocol.number("rest_window", Range::kPositive, spec.rest_window);
  spec.rest_speed = protocol.number("rest_speed", Range::kPositive, spec.rest_speed);
  spec.rest_phi_tolerance =
      protocol.number("rest_phi_tolerance", Range::kPositive, spec.rest_phi_tolerance);
  spec.preparation_time =
      protocol.number("preparation_time", Range::kPositive, spec.preparation_time);
  if (protocol.has("max_relaxation")) {
    if (spec.settle != SettleMode::kAdaptive) {
      throw SceneError(protocol.path("max_relaxation"),
                       "only with settle \"adaptive\" (a fixed relaxation lasts the period)");
    }
    spec.max_relaxation = protocol.number("max_relaxation", Range::kPositive, 0.0);
  }
  return spec;
}

MeasureSpec measure_from(const Object& scene) {
  MeasureSpec spec;
  if (!scene.has("measure")) return spec;
  const Object measure(scene.at("measure"), "measure");
  measure.allow_only({"test_volume", "stress", "segregation"});
  if (measure.has_value("test_volume")) {
    const Object volume(measure.at("test_volume"), measure.path("test_volume"));
    volume.allow_only({"x", "y", "size"});
    spec.test_volume = TestVolume{volume.number("x", Range::kAny), volume.number("y", Range::kAny),
                                  volume.number("size", Range::kPositive)};
  }
  spec.stress = measure.boolean("stress", false);
  spec.segregation = measure.boolean("segregation", false);
  return spec;
}

void check_grains_have_floor(const Scene& scene) {
  if (!scene.grains.empty() && !scene.box) {
    fail("grains", "placed grains need a box with a floor");
  }
  if (scene.grains.empty() && scene.bodies.empty()) {
    fail("grains", "a scene needs grains or bodies; both are empty or absent");
  }
}

// A grain wider than the box cannot be placed at all.
void check_grains_fit_box(const Scene& scene) {
  if (!scene.box) return;
  for (std::size_t i = 0; i < scene.grains.size(); ++i) {
    const double diameter = 2.0 * scene.grains[i].circumradius;
    if (diameter >= scene.box->width) {
      fail(element_path("grains", i) + ".circumradius", "grain diameter " + describe(diameter) +
                                                            " does not fit in box width " +
                                                            describe(scene.box->width));
    }
  }
}

void check_rotation_has_lid(const Scene& scene) {
  if (scene.protocol.kind == ProtocolKind::kRotatingG && !(scene.box && scene.box->height)) {
    fail("box.height", "rotating_g needs a closed box");
  }
}

void check_test_volume_fits(const Scene& scene) {
  // Without walls there is no inner region to hold the square to.
  if (!scene.measure.test_volume || !scene.box) return;
  const TestVolume& v = *scene.measure.test_volume;
  const BoxSpec& box = *scene.box;
  // Slack for decimal inputs like 0.08 + 0.4 that fill the width exactly on paper.
  const double slack = 1e-12 * box.width;
  bool fits = v.x >= -slack && v.y >= -slack && v.x + v.size <= box.width + slack;
  if (box.height) fits = fits && v.y + v.size <= *box.height + slack;
  if (!fits) {
    const std::string region = "[0, " + describe(box.width) + "] x [0, " +
                               (box.height ? describe(*box.height) : std::string("inf")) + ")";
    fail("measure.test_volume", "square at (" + describe(v.x) + ", " + describe(v.y) +
                                    ") with size " + describe(v.size) +
                                    " does not fit inside the box's inner region " + region);
  }
}

}  // namespace

std::uint64_t scene_seed(const json& j) { return seed_from(Object(j, "")); }

Scene parse_scene(const json& j) {
  if (!j.is_object()) fail("", "a scene must be a JSON object (got " + describe(j) + ")");
  const Object root(j, "");
  root.allow_only({"name", "seed", "box", "grains", "bodies", "material", "time_step", "integrator",
                   "gravity", "protocol", "measure", "checkpoint_every", "threads"});
  Scene scene;
  scene.name = name_from(root);
  scene.seed = seed_from(root);
  scene.box = box_from(root);
  scene.bodies = bodies_from(root);
  scene.grains = grains_from(root, scene.bodies.size());
  scene.material = material_from(root);
  scene.time_step = root.number("time_step", Range::kPositive, scene.time_step);
  scene.integrator = integrator_from(root);
  scene.gravity = gravity_from(root);
  scene.protocol = protocol_from(root);
  scene.measure = measure_from(root);
  scene.checkpoint_every = root.integer("checkpoint_every", 1, kIntMax, scene.checkpoint_every);
  scene.threads = root.integer("threads", 1, kMaxThreads, scene.threads);
  check_grains_have_floor(scene);
  check_grains_fit_box(scene);
  check_rotation_has_lid(scene);
  check_test_volume_fits(scene);
  scene.source = j;
  return scene;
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
  text.resize(kMaxSceneFileBytes + 1);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) fail("", "cannot read scene file " + path + ": " + std::strerror(errno));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxSceneFileBytes) {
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

Scene load_scene_file(const std::string& path) { return parse_scene(load_json_file(path)); }

int total_grain_count(const Scene& scene) {
  std::int64_t total = static_cast<std::int64_t>(scene.bodies.size());
  for (const GrainGroup& group : scene.grains) total += group.count;
  return static_cast<int>(total);
}

}  // namespace edwards
