#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "engine/experiment/scene.h"

namespace edwards {
namespace {

using json = nlohmann::json;

// The example scene of docs/running.md, verbatim.
json example_scene() {
  return json::parse(R"({
  "name": "negative-g-20",
  "seed": 1,
  "box": {"width": 0.48, "height": null},
  "grains": [
    {"count": 544, "sides": 10, "circumradius": 0.009},
    {"count": 640, "sides": 10, "circumradius": 0.00636}
  ],
  "bodies": [],
  "material": {"young_modulus": 1000, "friction": 0.6, "damping": 0.5, "density": 1.0},
  "time_step": 5e-5,
  "integrator": "gear6",
  "gravity": [0, -9.81],
  "protocol": {"kind": "negative_g", "pulse_accel": 20.0, "pulse_duration": 0.1,
               "period": 3.0, "taps": 3000},
  "measure": {"test_volume": {"x": 0.04, "y": 0.06, "size": 0.4},
              "stress": false, "segregation": false}
})");
}

// The smallest valid scene: one grain group in an open box, plain integration.
json minimal_scene() {
  return json::parse(R"({
  "box": {"width": 0.5},
  "grains": [{"count": 10, "sides": 6, "circumradius": 0.01}],
  "protocol": {"kind": "none", "duration": 1.0}
})");
}

// A closed box with one body, turned by rotating_g.
json rotating_scene() {
  return json::parse(R"({
  "box": {"width": 0.5, "height": 0.5},
  "bodies": [{"sides": 5, "circumradius": 0.02, "x": 0.25, "y": 0.1}],
  "protocol": {"kind": "rotating_g", "omega": 1.0, "taps": 4}
})");
}

json edited(json j, const std::string& pointer, const json& value) {
  j[json::json_pointer(pointer)] = value;
  return j;
}

json erased(json j, const std::string& pointer) {
  const json::json_pointer p(pointer);
  j[p.parent_pointer()].erase(p.back());
  return j;
}

// The field of the SceneError that parsing throws, or a marker when it throws none.
std::string error_field(const json& j) {
  try {
    parse_scene(j);
  } catch (const SceneError& e) {
    return e.field();
  }
  return "<no error>";
}

std::string error_message(const json& j) {
  try {
    parse_scene(j);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "<no error>";
}

struct ErrorCase {
  json scene;
  std::string field;
};

void expect_fields(const std::vector<ErrorCase>& cases) {
  for (const ErrorCase& c : cases) {
    SCOPED_TRACE(c.scene.dump());
    EXPECT_EQ(error_field(c.scene), c.field);
  }
}

TEST(Scene, ExampleParsesToItsValues) {
  const Scene s = parse_scene(example_scene());
  EXPECT_EQ(s.name, "negative-g-20");
  EXPECT_EQ(s.seed, 1u);
  ASSERT_TRUE(s.box.has_value());
  EXPECT_DOUBLE_EQ(s.box->width, 0.48);
  EXPECT_FALSE(s.box->height.has_value());
  EXPECT_DOUBLE_EQ(s.box->wall_height, 2.0);
  EXPECT_DOUBLE_EQ(s.box->wall_thickness, 0.05);
  ASSERT_EQ(s.grains.size(), 2u);
  EXPECT_EQ(s.grains[0].count, 544);
  EXPECT_EQ(s.grains[0].sides, 10);
  EXPECT_DOUBLE_EQ(s.grains[0].circumradius, 0.009);
  EXPECT_EQ(s.grains[1].count, 640);
  EXPECT_DOUBLE_EQ(s.grains[1].circumradius, 0.00636);
  EXPECT_TRUE(s.bodies.empty());
  EXPECT_DOUBLE_EQ(s.material.young_modulus, 1000.0);
  EXPECT_DOUBLE_EQ(s.material.friction, 0.6);
  EXPECT_DOUBLE_EQ(s.material.damping, 0.5);
  EXPECT_DOUBLE_EQ(s.material.density, 1.0);
  EXPECT_DOUBLE_EQ(s.time_step, 5e-5);
  EXPECT_EQ(s.integrator, IntegratorKind::kGear6);
  EXPECT_DOUBLE_EQ(s.gravity.x, 0.0);
  EXPECT_DOUBLE_EQ(s.gravity.y, -9.81);
  EXPECT_EQ(s.protocol.kind, ProtocolKind::kNegativeG);
  EXPECT_DOUBLE_EQ(s.protocol.pulse_accel, 20.0);
  EXPECT_DOUBLE_EQ(s.protocol.pulse_duration, 0.1);
  EXPECT_DOUBLE_EQ(s.protocol.period, 3.0);
  EXPECT_EQ(s.protocol.taps, 3000);
  EXPECT_EQ(s.protocol.settle, SettleMode::kFixed);
  ASSERT_TRUE(s.measure.test_volume.has_value());
  EXPECT_DOUBLE_EQ(s.measure.test_volume->x, 0.04);
  EXPECT_DOUBLE_EQ(s.measure.test_volume->y, 0.06);
  EXPECT_DOUBLE_EQ(s.measure.test_volume->size, 0.4);
  EXPECT_FALSE(s.measure.stress);
  EXPECT_FALSE(s.measure.segregation);
  EXPECT_EQ(s.checkpoint_every, 10);
  EXPECT_EQ(total_grain_count(s), 544 + 640);
}

TEST(Scene, MaxRelaxationOnlyWithAdaptiveSettlingAndPositive) {
  const json fixed = edited(rotating_scene(), "/protocol/max_relaxation", 6.0);
  EXPECT_EQ(error_field(fixed), "protocol.max_relaxation");
  const json adaptive = edited(fixed, "/protocol/settle", "adaptive");
  EXPECT_EQ(parse_scene(adaptive).protocol.max_relaxation, 6.0);
  EXPECT_EQ(error_field(edited(adaptive, "/protocol/max_relaxation", -1.0)),
            "protocol.max_relaxation");
  EXPECT_FALSE(parse_scene(rotating_scene()).protocol.max_relaxation.has_value());
}

TEST(Scene, DefaultsFillAbsentKeys) {
  const Scene s = parse_scene(minimal_scene());
  EXPECT_EQ(s.name, "scene");
  EXPECT_EQ(s.seed, 1u);
  ASSERT_TRUE(s.box.has_value());
  EXPECT_FALSE(s.box->height.has_value());
  EXPECT_DOUBLE_EQ(s.box->wall_height, 2.0);
  EXPECT_DOUBLE_EQ(s.box->wall_thickness, 0.05);
  EXPECT_DOUBLE_EQ(s.material.young_modulus, 1000.0);
  EXPECT_DOUBLE_EQ(s.material.friction, 0.6);
  EXPECT_DOUBLE_EQ(s.material.damping, 0.5);
  EXPECT_DOUBLE_EQ(s.material.density, 1.0);
  EXPECT_DOUBLE_EQ(s.time_step, 1e-5);
  EXPECT_EQ(s.integrator, IntegratorKind::kGear6);
  EXPECT_DOUBLE_EQ(s.gravity.x, 0.0);
  EXPECT_DOUBLE_EQ(s.gravity.y, -9.81);
  EXPECT_EQ(s.protocol.kind, ProtocolKind::kNone);
  EXPECT_DOUBLE_EQ(s.protocol.duration, 1.0);
  EXPECT_FALSE(s.measure.test_volume.has_value());
  EXPECT_FALSE(s.measure.stress);
  EXPECT_FALSE(s.measure.segregation);
  EXPECT_EQ(s.checkpoint_every, 10);
}

TEST(Scene, NegativeGDefaults) {
  json j = example_scene();
  j["protocol"] = {{"kind", "negative_g"}, {"pulse_accel", 0}, {"taps", 1}};
  const Scene s = parse_scene(j);
  EXPECT_DOUBLE_EQ(s.protocol.pulse_accel, 0.0);
  EXPECT_DOUBLE_EQ(s.protocol.pulse_duration, 0.1);
  EXPECT_DOUBLE_EQ(s.protocol.period, 3.0);
  EXPECT_EQ(s.protocol.taps, 1);
  EXPECT_EQ(s.protocol.settle, SettleMode::kFixed);
}

TEST(Scene, ExplicitValuesOverrideDefaults) {
  json j = example_scene();
  j["seed"] = 18446744073709551615u;
  j["box"] = {{"width", 1.0}, {"height", 2.0}, {"wall_height", 3.0}, {"wall_thickness", 0.1}};
  j["integrator"] = "verlet";
  j["gravity"] = {1.5, -2};
  j["checkpoint_every"] = 7;
  j["protocol"]["settle"] = "adaptive";
  j["measure"] = {{"stress", true}, {"segregation", true}};
  const Scene s = parse_scene(j);
  EXPECT_EQ(s.seed, 18446744073709551615u);
  ASSERT_TRUE(s.box->height.has_value());
  EXPECT_DOUBLE_EQ(*s.box->height, 2.0);
  EXPECT_DOUBLE_EQ(s.box->wall_height, 3.0);
  EXPECT_DOUBLE_EQ(s.box->wall_thickness, 0.1);
  EXPECT_EQ(s.integrator, IntegratorKind::kVerlet);
  EXPECT_DOUBLE_EQ(s.gravity.x, 1.5);
  EXPECT_DOUBLE_EQ(s.gravity.y, -2.0);
  EXPECT_EQ(s.checkpoint_every, 7);
  EXPECT_EQ(s.protocol.settle, SettleMode::kAdaptive);
  EXPECT_TRUE(s.measure.stress);
  EXPECT_TRUE(s.measure.segregation);
  EXPECT_FALSE(s.measure.test_volume.has_value());
}

TEST(Scene, BodiesReadPositionsAndDefaultVelocities) {
  json j = rotating_scene();
  j["bodies"].push_back({{"sides", 3},
                         {"circumradius", 0.01},
                         {"x", 0.1},
                         {"y", 0.2},
                         {"angle", 0.5},
                         {"vx", 1},
                         {"vy", -2},
                         {"omega", 3}});
  const Scene s = parse_scene(j);
  ASSERT_EQ(s.bodies.size(), 2u);
  EXPECT_EQ(s.bodies[0].sides, 5);
  EXPECT_DOUBLE_EQ(s.bodies[0].position.x, 0.25);
  EXPECT_DOUBLE_EQ(s.bodies[0].position.y, 0.1);
  EXPECT_DOUBLE_EQ(s.bodies[0].angle, 0.0);
  EXPECT_DOUBLE_EQ(s.bodies[0].velocity.x, 0.0);
  EXPECT_DOUBLE_EQ(s.bodies[0].velocity.y, 0.0);
  EXPECT_DOUBLE_EQ(s.bodies[0].omega, 0.0);
  EXPECT_EQ(s.bodies[1].sides, 3);
  EXPECT_DOUBLE_EQ(s.bodies[1].angle, 0.5);
  EXPECT_DOUBLE_EQ(s.bodies[1].velocity.x, 1.0);
  EXPECT_DOUBLE_EQ(s.bodies[1].velocity.y, -2.0);
  EXPECT_DOUBLE_EQ(s.bodies[1].omega, 3.0);
  EXPECT_EQ(total_grain_count(s), 2);
}

TEST(Scene, BodiesNeedNoBox) {
  json j = rotating_scene();
  j.erase("box");
  j["protocol"] = {{"kind", "none"}, {"duration", 0.5}};
  const Scene s = parse_scene(j);
  EXPECT_FALSE(s.box.has_value());
  EXPECT_EQ(parse_scene(edited(j, "/box", nullptr)).box.has_value(), false);
}

TEST(Scene, RotatingGFrequencyBecomesAngularVelocity) {
  json j = erased(rotating_scene(), "/protocol/omega");
  j["protocol"]["frequency"] = 0.5;
  const Scene s = parse_scene(j);
  EXPECT_EQ(s.protocol.kind, ProtocolKind::kRotatingG);
  EXPECT_DOUBLE_EQ(s.protocol.omega, 2.0 * std::numbers::pi * 0.5);
  EXPECT_DOUBLE_EQ(s.protocol.rest, 3.0);
  EXPECT_EQ(s.protocol.taps, 4);
}

TEST(Scene, RotatingGOmegaIsTakenAsGiven) {
  const Scene s = parse_scene(edited(rotating_scene(), "/protocol/rest", 0));
  EXPECT_DOUBLE_EQ(s.protocol.omega, 1.0);
  EXPECT_DOUBLE_EQ(s.protocol.rest, 0.0);
}

TEST(Scene, SourceKeepsTheInputAsGiven) {
  const json input = example_scene();
  const Scene s = parse_scene(input);
  EXPECT_EQ(s.source, input);
  // Reparsing the stored source gives the same scene.
  const Scene again = parse_scene(json::parse(s.source.dump()));
  EXPECT_EQ(again.source, input);
  EXPECT_EQ(again.name, s.name);
  EXPECT_EQ(total_grain_count(again), total_grain_count(s));
  // Defaults are not written into the source.
  EXPECT_FALSE(parse_scene(minimal_scene()).source.contains("seed"));
}

TEST(Scene, IntegralFloatsAreIntegers) {
  json j = example_scene();
  j["grains"][0]["count"] = 3.0;
  j["grains"][0]["sides"] = 7.0;
  j["protocol"]["taps"] = 2.0;
  j["seed"] = 42.0;
  j["checkpoint_every"] = 5.0;
  const Scene s = parse_scene(j);
  EXPECT_EQ(s.grains[0].count, 3);
  EXPECT_EQ(s.grains[0].sides, 7);
  EXPECT_EQ(s.protocol.taps, 2);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.checkpoint_every, 5);
}

TEST(Scene, NonIntegralFloatsAreNotIntegers) {
  const json base = example_scene();
  expect_fields({
      {edited(base, "/grains/0/count", 3.5), "grains[0].count"},
      {edited(base, "/grains/1/sides", 10.5), "grains[1].sides"},
      {edited(base, "/protocol/taps", 1.5), "protocol.taps"},
      {edited(base, "/seed", 1.5), "seed"},
      {edited(base, "/checkpoint_every", 2.5), "checkpoint_every"},
  });
  EXPECT_EQ(error_message(edited(base, "/grains/0/count", 3.5)),
            "grains[0].count: must be an integer >= 1 (got 3.5)");
}

TEST(Scene, UnknownKeysAreNamedByPath) {
  const json example = example_scene();
  const json body = rotating_scene();
  expect_fields({
      {edited(example, "/colour", 1), "colour"},
      {edited(example, "/box/depth", 1), "box.depth"},
      {edited(example, "/grains/1/radius", 1), "grains[1].radius"},
      {edited(body, "/bodies/0/z", 1), "bodies[0].z"},
      {edited(example, "/material/poisson", 0.3), "material.poisson"},
      {edited(example, "/protocol/pulse_acel", 1), "protocol.pulse_acel"},
      {edited(example, "/measure/volume", 1), "measure.volume"},
      {edited(example, "/measure/test_volume/width", 1), "measure.test_volume.width"},
  });
  EXPECT_EQ(error_message(edited(example, "/protocol/pulse_acel", 1)),
            "protocol.pulse_acel: unknown key; expected one of: kind, pulse_accel, "
            "pulse_duration, period, taps, settle, rest_window, rest_speed, rest_phi_tolerance, "
            "preparation_time, max_relaxation");
  EXPECT_EQ(error_message(edited(example, "/box/depth", 1)),
            "box.depth: unknown key; expected one of: width, height, wall_height, "
            "wall_thickness");
}

TEST(Scene, KeysOfAnotherProtocolKindAreNamed) {
  const json example = example_scene();
  const json rotating = rotating_scene();
  const json none = minimal_scene();
  expect_fields({
      {edited(example, "/protocol/omega", 1), "protocol.omega"},
      {edited(example, "/protocol/duration", 1), "protocol.duration"},
      {edited(rotating, "/protocol/period", 1), "protocol.period"},
      {edited(none, "/protocol/taps", 1), "protocol.taps"},
      {edited(none, "/protocol/settle", "fixed"), "protocol.settle"},
      {edited(none, "/protocol/pulse_accel", 1), "protocol.pulse_accel"},
  });
  EXPECT_EQ(error_message(edited(example, "/protocol/omega", 1)),
            "protocol.omega: not a key of protocol kind negative_g");
}

TEST(Scene, WrongTypesAreNamed) {
  const json example = example_scene();
  const json body = rotating_scene();
  expect_fields({
      {json::array(), ""},
      {edited(example, "/name", 3), "name"},
      {edited(example, "/name", ""), "name"},
      {edited(example, "/seed", "1"), "seed"},
      {edited(example, "/seed", -1), "seed"},
      {edited(example, "/box", 0.48), "box"},
      {edited(example, "/box/width", "0.48"), "box.width"},
      {edited(example, "/box/height", true), "box.height"},
      {edited(example, "/grains", json::object()), "grains"},
      {edited(example, "/grains/0", 5), "grains[0]"},
      {edited(example, "/grains/0/count", "544"), "grains[0].count"},
      {edited(example, "/bodies", 1), "bodies"},
      {edited(body, "/bodies/0/x", "0.25"), "bodies[0].x"},
      {edited(body, "/bodies/0/angle", nullptr), "bodies[0].angle"},
      {edited(example, "/material", json::array()), "material"},
      {edited(example, "/material/friction", false), "material.friction"},
      {edited(example, "/time_step", "5e-5"), "time_step"},
      {edited(example, "/integrator", "euler"), "integrator"},
      {edited(example, "/integrator", 1), "integrator"},
      {edited(example, "/gravity", -9.81), "gravity"},
      {edited(example, "/gravity", {0, -9.81, 0}), "gravity"},
      {edited(example, "/gravity", {0, "down"}), "gravity[1]"},
      {edited(example, "/protocol", "negative_g"), "protocol"},
      {edited(example, "/protocol/kind", "tap"), "protocol.kind"},
      {edited(example, "/protocol/kind", 1), "protocol.kind"},
      {edited(example, "/protocol/settle", "slow"), "protocol.settle"},
      {edited(example, "/measure", true), "measure"},
      {edited(example, "/measure/stress", 1), "measure.stress"},
      {edited(example, "/measure/segregation", "no"), "measure.segregation"},
      {edited(example, "/measure/test_volume", 0.4), "measure.test_volume"},
      {edited(example, "/checkpoint_every", "10"), "checkpoint_every"},
  });
}

TEST(Scene, MissingRequiredKeysAreNamed) {
  const json example = example_scene();
  const json body = rotating_scene();
  expect_fields({
      {erased(example, "/protocol"), "protocol"},
      {erased(example, "/protocol/kind"), "protocol.kind"},
      {erased(example, "/box/width"), "box.width"},
      {erased(example, "/grains/0/count"), "grains[0].count"},
      {erased(example, "/grains/1/sides"), "grains[1].sides"},
      {erased(example, "/grains/1/circumradius"), "grains[1].circumradius"},
      {erased(body, "/bodies/0/x"), "bodies[0].x"},
      {erased(body, "/bodies/0/y"), "bodies[0].y"},
      {erased(body, "/bodies/0/sides"), "bodies[0].sides"},
      {erased(example, "/protocol/pulse_accel"), "protocol.pulse_accel"},
      {erased(example, "/protocol/taps"), "protocol.taps"},
      {erased(body, "/protocol/taps"), "protocol.taps"},
      {erased(minimal_scene(), "/protocol/duration"), "protocol.duration"},
      {erased(example, "/measure/test_volume/size"), "measure.test_volume.size"},
  });
}

TEST(Scene, ValuesOutOfRangeAreNamed) {
  const json example = example_scene();
  const json body = rotating_scene();
  expect_fields({
      {edited(example, "/time_step", -1e-5), "time_step"},
      {edited(example, "/time_step", 0), "time_step"},
      {edited(example, "/box/width", 0), "box.width"},
      {edited(example, "/box/height", -1), "box.height"},
      {edited(example, "/box/wall_height", 0), "box.wall_height"},
      {edited(example, "/box/wall_thickness", -0.05), "box.wall_thickness"},
      {edited(example, "/grains/0/count", 0), "grains[0].count"},
      {edited(example, "/grains/1/sides", 2), "grains[1].sides"},
      {edited(example, "/grains/1/sides", 65), "grains[1].sides"},
      {edited(example, "/grains/1/circumradius", 0), "grains[1].circumradius"},
      {edited(body, "/bodies/0/sides", 100), "bodies[0].sides"},
      {edited(body, "/bodies/0/circumradius", -0.02), "bodies[0].circumradius"},
      {edited(example, "/material/young_modulus", 0), "material.young_modulus"},
      {edited(example, "/material/friction", -0.1), "material.friction"},
      {edited(example, "/material/damping", -0.5), "material.damping"},
      {edited(example, "/material/density", 0), "material.density"},
      {edited(example, "/protocol/pulse_accel", -1), "protocol.pulse_accel"},
      {edited(example, "/protocol/pulse_duration", 0), "protocol.pulse_duration"},
      {edited(example, "/protocol/period", 0.1), "protocol.period"},
      {edited(erased(example, "/protocol/period"), "/protocol/pulse_duration", 3.5),
       "protocol.pulse_duration"},
      {edited(example, "/protocol/taps", 0), "protocol.taps"},
      {edited(example, "/protocol/taps", 3000000000.0), "protocol.taps"},
      {edited(minimal_scene(), "/protocol/duration", 0), "protocol.duration"},
      {edited(body, "/protocol/omega", 0), "protocol.omega"},
      {edited(body, "/protocol/rest", -1), "protocol.rest"},
      {edited(example, "/measure/test_volume/size", 0), "measure.test_volume.size"},
      {edited(example, "/checkpoint_every", 0), "checkpoint_every"},
  });
  EXPECT_EQ(error_message(edited(example, "/time_step", -1e-5)),
            "time_step: must be a finite number > 0 (got -1e-05)");
  EXPECT_EQ(error_message(edited(example, "/grains/1/sides", 65)),
            "grains[1].sides: must be an integer in 3..64 (got 65)");
}

TEST(Scene, NonFiniteNumbersAreRejected) {
  // JSON text cannot hold these, but a json built in code can.
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const json example = example_scene();
  expect_fields({
      {edited(example, "/time_step", inf), "time_step"},
      {edited(example, "/gravity/0", nan), "gravity[0]"},
      {edited(example, "/box/width", inf), "box.width"},
      {edited(example, "/grains/0/count", inf), "grains[0].count"},
      {edited(example, "/seed", nan), "seed"},
      {edited(rotating_scene(), "/bodies/0/vx", -inf), "bodies[0].vx"},
  });
  EXPECT_EQ(error_message(edited(example, "/time_step", inf)),
            "time_step: must be a finite number > 0 (got inf)");
}

TEST(Scene, RotatingGNeedsExactlyOneOfOmegaAndFrequency) {
  const json both = edited(rotating_scene(), "/protocol/frequency", 1.0);
  EXPECT_EQ(error_field(both), "protocol.frequency");
  EXPECT_EQ(error_field(erased(rotating_scene(), "/protocol/omega")), "protocol.omega");
  const json zero_frequency =
      edited(erased(rotating_scene(), "/protocol/omega"), "/protocol/frequency", 0);
  EXPECT_EQ(error_field(zero_frequency), "protocol.frequency");
}

TEST(Scene, RotatingGTurnsCounterClockwiseUnlessTheSenseSaysClockwise) {
  EXPECT_FALSE(parse_scene(rotating_scene()).protocol.clockwise);
  EXPECT_FALSE(parse_scene(edited(rotating_scene(), "/protocol/sense", "counterclockwise"))
                   .protocol.clockwise);
  EXPECT_TRUE(
      parse_scene(edited(rotating_scene(), "/protocol/sense", "clockwise")).protocol.clockwise);
  EXPECT_EQ(error_field(edited(rotating_scene(), "/protocol/sense", "cw")), "protocol.sense");
  EXPECT_EQ(error_field(edited(rotating_scene(), "/protocol/sense", 1)), "protocol.sense");
  json negative = example_scene();
  negative["protocol"]["sense"] = "clockwise";
  EXPECT_EQ(error_field(negative), "protocol.sense");  // not a key of negative_g
}

TEST(Scene, RotatingGNeedsALid) {
  EXPECT_EQ(error_field(edited(rotating_scene(), "/box/height", nullptr)), "box.height");
  EXPECT_EQ(error_message(erased(rotating_scene(), "/box/height")),
            "box.height: rotating_g needs a closed box");
  EXPECT_EQ(error_field(erased(rotating_scene(), "/box")), "box.height");
}

TEST(Scene, GrainsNeedABox) {
  EXPECT_EQ(error_message(erased(minimal_scene(), "/box")),
            "grains: placed grains need a box with a floor");
  EXPECT_EQ(error_field(edited(minimal_scene(), "/box", nullptr)), "grains");
  // An empty grains list needs no box.
  json j = erased(rotating_scene(), "/box");
  j["grains"] = json::array();
  j["protocol"] = {{"kind", "none"}, {"duration", 1}};
  EXPECT_NO_THROW(parse_scene(j));
}

TEST(Scene, GrainsWiderThanTheBoxAreRejected) {
  EXPECT_EQ(error_field(edited(minimal_scene(), "/grains/0/circumradius", 0.25)),
            "grains[0].circumradius");
}

TEST(Scene, ASceneNeedsGrainsOrBodies) {
  json j = minimal_scene();
  j.erase("grains");
  EXPECT_EQ(error_field(j), "grains");
  j["grains"] = json::array();
  j["bodies"] = json::array();
  EXPECT_EQ(error_field(j), "grains");
}

TEST(Scene, TotalGrainCountIsLimited) {
  json j = minimal_scene();
  j["grains"][0]["count"] = kMaxSceneGrains;
  EXPECT_EQ(total_grain_count(parse_scene(j)), kMaxSceneGrains);
  j["grains"].push_back({{"count", 1}, {"sides", 3}, {"circumradius", 0.01}});
  EXPECT_EQ(error_field(j), "grains");
  // A count beyond int is the same error, not an overflow.
  EXPECT_EQ(error_field(edited(minimal_scene(), "/grains/0/count", 1e15)), "grains");
  // Bodies count too.
  json with_body = edited(minimal_scene(), "/grains/0/count", kMaxSceneGrains);
  with_body["bodies"] = {{{"sides", 3}, {"circumradius", 0.01}, {"x", 0.2}, {"y", 0.2}}};
  EXPECT_EQ(error_field(with_body), "grains");
}

TEST(Scene, TestVolumeMustFitInsideTheBox) {
  const json example = example_scene();
  expect_fields({
      {edited(example, "/measure/test_volume/x", 0.1), "measure.test_volume"},
      {edited(example, "/measure/test_volume/x", -0.01), "measure.test_volume"},
      {edited(example, "/measure/test_volume/y", -0.01), "measure.test_volume"},
      {edited(edited(example, "/box/height", 0.3), "/measure/test_volume/y", 0.0),
       "measure.test_volume"},
  });
  // Filling the width exactly is fine; so is any height in an open box.
  EXPECT_NO_THROW(parse_scene(edited(example, "/measure/test_volume/x", 0.08)));
  EXPECT_NO_THROW(parse_scene(edited(example, "/measure/test_volume/y", 100.0)));
  EXPECT_NO_THROW(parse_scene(edited(example, "/measure/test_volume", nullptr)));
}

TEST(Scene, EnumNamesMatchTheSceneFile) {
  EXPECT_EQ(protocol_kind_name(ProtocolKind::kNone), "none");
  EXPECT_EQ(protocol_kind_name(ProtocolKind::kNegativeG), "negative_g");
  EXPECT_EQ(protocol_kind_name(ProtocolKind::kRotatingG), "rotating_g");
  EXPECT_EQ(settle_mode_name(SettleMode::kFixed), "fixed");
  EXPECT_EQ(settle_mode_name(SettleMode::kAdaptive), "adaptive");
  EXPECT_EQ(integrator_name(IntegratorKind::kGear6), "gear6");
  EXPECT_EQ(integrator_name(IntegratorKind::kVerlet), "verlet");
}

// A file in the temporary directory, removed at the end of the test.
class SceneFile : public ::testing::Test {
 protected:
  void TearDown() override { std::filesystem::remove(path_); }

  const std::string& write(const std::string& text) {
    std::ofstream(path_, std::ios::binary) << text;
    return path_;
  }

  std::string path_ = (std::filesystem::temp_directory_path() /
                       ("edwards_scene_test_" + std::to_string(::getpid()) + "_" +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".json"))
                          .string();
};

TEST_F(SceneFile, LoadsAValidScene) {
  const Scene s = load_scene_file(write(example_scene().dump(2)));
  EXPECT_EQ(s.name, "negative-g-20");
  EXPECT_EQ(s.source, example_scene());
}

TEST_F(SceneFile, MissingFileIsReported) {
  try {
    load_scene_file(path_);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "");
    EXPECT_EQ(std::string(e.what()),
              ": cannot open scene file " + path_ + ": No such file or directory");
  }
}

TEST_F(SceneFile, SyntaxErrorGivesTheBytePosition) {
  write("{\"a\": x}");
  try {
    load_scene_file(path_);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "");
    const std::string prefix = ": " + path_ + ": JSON syntax error at byte 7: ";
    EXPECT_EQ(std::string(e.what()).substr(0, prefix.size()), prefix);
  }
}

TEST_F(SceneFile, NumbersBeyondDoubleAreRejected) {
  write(edited(example_scene(), "/time_step", 1.0).dump().replace(0, 1, "{\"x\": 1e400,"));
  try {
    load_scene_file(path_);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "");
  }
}

TEST_F(SceneFile, DuplicateKeysAreRejected) {
  write(R"({"box": {"width": 0.48, "width": 0.5}})");
  try {
    load_scene_file(path_);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "");
    EXPECT_NE(std::string(e.what()).find("duplicate key \"width\""), std::string::npos);
  }
  // The same key in different objects is fine.
  json j = example_scene();
  j["measure"]["test_volume"] = {{"x", 0.04}, {"y", 0.06}, {"size", 0.4}};
  j["bodies"] = {{{"sides", 3}, {"circumradius", 0.01}, {"x", 0.1}, {"y", 0.5}},
                 {{"sides", 3}, {"circumradius", 0.01}, {"x", 0.2}, {"y", 0.5}}};
  EXPECT_NO_THROW(load_scene_file(write(j.dump())));
}

TEST_F(SceneFile, FilesOver16MiBAreRefused) {
  // Valid JSON of 16 MiB + 1 byte: refused by size, not by content.
  std::string text = example_scene().dump();
  text.insert(1, kMaxSceneFileBytes + 1 - text.size(), ' ');
  ASSERT_EQ(text.size(), kMaxSceneFileBytes + 1);
  write(text);
  EXPECT_THROW(load_scene_file(path_), SceneError);
  text.erase(1, 1);
  write(text);
  EXPECT_NO_THROW(load_scene_file(path_));
}

TEST_F(SceneFile, SceneErrorsInAFileNameTheKey) {
  write(edited(example_scene(), "/protocol/pulse_acel", 1).dump());
  try {
    load_scene_file(path_);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "protocol.pulse_acel");
  }
}

}  // namespace
}  // namespace edwards
