#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/dynamics/world.h"
#include "engine/experiment/scene_error.h"
#include "engine/experiment/strict_json.h"
#include "engine/geometry/vec2.h"

namespace edwards {

// Walls left, right and bottom (inner width `width`, floor at y = 0, left wall at x = 0) and
// an optional lid at y = `height`.
struct BoxSpec {
  double width = 0.48;
  std::optional<double> height;  // lid; absent = open box
  double wall_height = 2.0;      // side walls of an open box
  double wall_thickness = 0.05;
};

// A group of grains placed by the engine from the seed (loose random packing above the floor).
struct GrainGroup {
  int count = 0;
  int sides = 10;
  double circumradius = 0.0;
};

// A grain placed exactly.
struct BodySpec {
  int sides = 10;
  double circumradius = 0.0;
  Vec2 position;
  double angle = 0.0;  // radians; angle 0 puts a vertex on the +x axis
  Vec2 velocity;
  double omega = 0.0;
};

// Defaults are the engine's (ContactMaterial, WorldConfig): one home for each.
struct MaterialSpec {
  double young_modulus = ContactMaterial{}.young_modulus;  // 2D Young's modulus E, N/m
  double friction = ContactMaterial{}.friction;            // Coulomb coefficient mu
  double damping = ContactMaterial{}.damping;              // normal dissipation strength gamma
  double density = WorldConfig{}.density;                  // areal density, kg/m^2
};

enum class ProtocolKind { kNone, kNegativeG, kRotatingG };
enum class SettleMode { kFixed, kAdaptive };

// The names these values have in a scene file ("negative_g", "adaptive", "gear6").
std::string_view protocol_kind_name(ProtocolKind kind);
std::string_view settle_mode_name(SettleMode mode);
std::string_view integrator_name(IntegratorKind kind);

struct ProtocolSpec {
  ProtocolKind kind = ProtocolKind::kNone;
  double duration = 0.0;        // none: plain integration time, s
  double pulse_accel = 0.0;     // negative_g: upward acceleration during the pulse, m/s^2
  double pulse_duration = 0.1;  // negative_g: s
  double period = 3.0;          // negative_g: s
  double omega = 0.0;           // rotating_g: rad/s (from `omega` or 2 pi `frequency`)
  double rest = 3.0;            // rotating_g: s at rest after each turn
  // rotating_g: the turn's sense. The paper's g(t) = 9.81 (sin wt e_x - cos wt e_y) turns
  // counter-clockwise; clockwise is its mirror image (x -> -x), for symmetry checks.
  bool clockwise = false;
  int taps = 0;  // negative_g, rotating_g
  SettleMode settle = SettleMode::kFixed;
  // The rest criterion (paper: residual motion changes phi by less than 1e-5): over the last
  // `rest_window` seconds phi changed by less than `rest_phi_tolerance` and the grains' rms
  // speed sqrt(2 KE / M) is below `rest_speed`.
  double rest_window = 0.1;  // s
  double rest_phi_tolerance = 1e-5;
  // Measured: this model's piles keep a residual rms speed of about 1 mm/s after settling
  // (the chord-midpoint contact lets faces rock, docs/physics.md) while phi wanders by ~1e-5
  // per 0.1 s; the speed bound guards against measuring a flowing pile (0.1-1 m/s).
  double rest_speed = 5e-3;  // m/s
  // Longest pouring-and-settling before the first tap (it ends earlier at rest).
  double preparation_time = 10.0;  // s
  // settle "adaptive" only: the longest relaxation of a tap, s. Absent: the period less the
  // excitation (the paper's fixed tap length). Longer lets a pile that needs more than the
  // paper's 3 s come to rest before it is measured.
  std::optional<double> max_relaxation;
};

struct TestVolume {
  double x = 0.0;  // lower-left corner
  double y = 0.0;
  double size = 0.0;  // edge of the square
};

struct MeasureSpec {
  std::optional<TestVolume> test_volume;  // absent: the default square (see interfaces.md)
  bool stress = false;
  bool segregation = false;
};

struct Scene {
  std::string name = "scene";
  std::uint64_t seed = 1;
  std::optional<BoxSpec> box;
  std::vector<GrainGroup> grains;
  std::vector<BodySpec> bodies;
  MaterialSpec material;
  double time_step = WorldConfig{}.time_step;
  IntegratorKind integrator = WorldConfig{}.integrator;
  Vec2 gravity{0.0, -9.81};
  ProtocolSpec protocol;
  MeasureSpec measure;
  int checkpoint_every = 10;
  // Threads sharing each step of this scene's world: the same results for every count.
  int threads = WorldConfig{}.threads;
  nlohmann::json source;  // the scene as given, stored with every run
};

// Parses and validates a scene (format in docs/running.md). Strict: an unknown key, a
// wrong type, a missing required key or a value out of range throws SceneError naming the key.
Scene parse_scene(const nlohmann::json& j);

// The seed a scene JSON asks for, by the rules parse_scene applies ("seed" absent: 1; 5.0 is
// 5); throws SceneError naming "seed" for anything else.
std::uint64_t scene_seed(const nlohmann::json& j);

// Reads a scene file (strict_json::load_json_file), then parse_scene.
Scene load_scene_file(const std::string& path);

// Upper limit on total_grain_count; larger scenes are refused.
inline constexpr int kMaxSceneGrains = 1'000'000;

// Upper limit on the size of a scene file.
inline constexpr std::size_t kMaxSceneFileBytes = strict_json::kMaxFileBytes;

// Number of grains the scene will have: bodies plus the grains of every group.
int total_grain_count(const Scene& scene);

}  // namespace edwards
