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

namespace {

using json = nlohmann::json;
using strict_json::contains;
using strict_json::describe;
using strict_json::element_path;
using strict_json::fail;
using strict_json::join;
using strict_json::Keys;
using strict_json::kIntMax;
using strict_json::Object;
using strict_json::Range;
using strict_json::require_array;
using strict_json::to_bool;
using strict_json::to_choice;
using strict_json::to_int;
using strict_json::to_integer;
using strict_json::to_number;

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

// Keys each protocol kind takes: its own and, for the two tapping kinds, those of the tap loop.
// A key of another kind is reported as such, not as unknown.
const Keys kTapLoopKeys = {"taps",
                           "settle",
                           "rest_window",
                           "rest_speed",
                           "rest_phi_tolerance",
                           "preparation_time",
                           "max_relaxation"};
const Keys kNoneOwnKeys = {"duration"};
const Keys kNegativeGOwnKeys = {"pulse_accel", "pulse_duration", "period"};
const Keys kRotatingGOwnKeys = {"omega", "frequency", "rest", "sense"};
constexpr ProtocolKind kProtocolKinds[] = {ProtocolKind::kNone, ProtocolKind::kNegativeG,
                                           ProtocolKind::kRotatingG};

Keys protocol_keys(ProtocolKind kind) {
  Keys keys = {"kind"};
  const Keys& own = kind == ProtocolKind::kNone        ? kNoneOwnKeys
                    : kind == ProtocolKind::kNegativeG ? kNegativeGOwnKeys
                                                       : kRotatingGOwnKeys;
  keys.insert(keys.end(), own.begin(), own.end());
  if (kind != ProtocolKind::kNone)
    keys.insert(keys.end(), kTapLoopKeys.begin(), kTapLoopKeys.end());
  return keys;
}

// Every key of some protocol kind, each once, in the order of the kinds.
Keys all_protocol_keys() {
  Keys all;
  for (ProtocolKind kind : kProtocolKinds) {
    for (std::string_view key : protocol_keys(kind)) {
      if (!contains(all, key)) all.push_back(key);
    }
  }
  return all;
}

ProtocolKind protocol_kind_from(const Object& protocol) {
  const std::size_t i =
      to_choice(protocol.at("kind"), protocol.path("kind"), {"none", "negative_g", "rotating_g"});
  return kProtocolKinds[i];
}

void check_protocol_keys(const Object& protocol, ProtocolKind kind) {
  const Keys allowed = protocol_keys(kind);
  for (const auto& item : protocol.json_value().items()) {
    if (contains(allowed, item.key())) continue;
    const std::string path = protocol.path(item.key());
    if (!contains(all_protocol_keys(), item.key())) {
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
  if (protocol.has("sense")) {
    spec.clockwise = to_choice(protocol.at("sense"), protocol.path("sense"),
                               {"counterclockwise", "clockwise"}) == 1;
  }
}

ProtocolSpec protocol_from(const Object& scene) {
  const Object protocol(scene.at("protocol"), "protocol");
  // Unknown keys first, so a misspelt key is reported even when kind is missing too.
  if (!protocol.has("kind")) {
    protocol.allow_only(all_protocol_keys());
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

namespace {}  // namespace

Scene load_scene_file(const std::string& path) {
  return parse_scene(strict_json::load_json_file(path));
}

int total_grain_count(const Scene& scene) {
  std::int64_t total = static_cast<std::int64_t>(scene.bodies.size());
  for (const GrainGroup& group : scene.grains) total += group.count;
  return static_cast<int>(total);
}

}  // namespace edwards
