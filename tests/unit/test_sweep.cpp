#include <gtest/gtest.h>

#include <fstream>

#include "engine/experiment/scene.h"
#include "engine/experiment/sweep.h"

namespace edwards {
namespace {

using nlohmann::json;

std::string field_of(const json& j) {
  try {
    expand_sweep(j);
  } catch (const SceneError& e) {
    return e.field();
  }
  return "(no error)";
}

TEST(Sweep, ExpandsTheCartesianProductAndNamesEachScene) {
  const json file = {{"base", {{"name", "pile"}, {"protocol", {{"pulse_accel", 1}}}, {"seed", 1}}},
                     {"sweep", {{"protocol.pulse_accel", {6, 8, 10}}, {"seed", {1, 2}}}}};
  ASSERT_TRUE(is_sweep(file));
  const std::vector<json> scenes = expand_sweep(file);
  ASSERT_EQ(scenes.size(), 6u);
  EXPECT_EQ(scenes[0]["name"], "pile-pulse_accel=6-seed=1");
  EXPECT_EQ(scenes[1]["name"], "pile-pulse_accel=6-seed=2");  // the last key varies fastest
  EXPECT_EQ(scenes[5]["name"], "pile-pulse_accel=10-seed=2");
  EXPECT_EQ(scenes[4]["protocol"]["pulse_accel"], 10);
  EXPECT_EQ(scenes[4]["seed"], 1);
  EXPECT_FALSE(is_sweep(file["base"]));
}

TEST(Sweep, PointsAreTheScenesOfASweepOrTheSceneItself) {
  const json scene = {{"name", "pile"}, {"protocol", {{"pulse_accel", 1}}}};
  const json file = {{"base", scene}, {"sweep", {{"protocol.pulse_accel", {6, 8}}}}};
  EXPECT_EQ(sweep_points(file), expand_sweep(file));
  EXPECT_EQ(sweep_points(scene), std::vector<json>{scene});  // a sweep of one
}

TEST(Sweep, RefusesMalformedFilesNamingTheKey) {
  const json base = {{"protocol", {{"taps", 1}}}};
  EXPECT_EQ(field_of({{"sweep", {{"seed", {1}}}}}), "base");
  EXPECT_EQ(field_of({{"base", base}, {"sweep", json::object()}}), "sweep");
  EXPECT_EQ(field_of({{"base", base}, {"sweep", {{"seed", 3}}}}), "sweep.seed");
  EXPECT_EQ(field_of({{"base", base}, {"sweep", {{"seed", json::array()}}}}), "sweep.seed");
  EXPECT_EQ(field_of({{"base", base}, {"sweep", {{"box.width", {1}}}}}), "sweep.box.width");
  EXPECT_EQ(field_of({{"base", base}, {"sweep", {{"protocol..taps", {1}}}}}),
            "sweep.protocol..taps");
  EXPECT_EQ(field_of({{"base", base}, {"sweep", {{"seed", {1}}}}, {"extra", 1}}), "extra");
}

TEST(Sweep, ThePaperSweepsExpandIntoValidScenes) {
  for (const char* file : {"negative-g-480.sweep.json", "rotating-g-480.sweep.json"}) {
    std::ifstream in(std::string(EDWARDS_SOURCE_DIR "/scenes/paper/") + file);
    const std::vector<json> scenes = expand_sweep(json::parse(in));
    EXPECT_GE(scenes.size(), 2u) << file;
    for (const json& s : scenes) EXPECT_NO_THROW(parse_scene(s)) << s["name"];
  }
}

}  // namespace
}  // namespace edwards
