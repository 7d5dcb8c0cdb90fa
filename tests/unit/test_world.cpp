// Whole scenes: a pile settling, reproducibility, the time-step check.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/experiment/build_world.h"
#include "engine/experiment/measurement.h"

namespace edwards {
namespace {

Scene small_pile(int large, int small, double width) {
  Scene s;
  s.name = "small-pile";
  s.seed = 7;
  s.box = BoxSpec{};
  s.box->width = width;
  s.grains = {GrainGroup{large, 10, 0.009}, GrainGroup{small, 10, 0.00636}};
  s.protocol.kind = ProtocolKind::kNone;
  s.protocol.duration = 1.0;
  return s;
}

TEST(Pile, AFewHundredGrainsSettleToRestInsideTheBox) {
  Scene scene = small_pile(90, 110, 0.2);
  // Verlet at the paper's 5e-5 s: gear6 would need 1.8e-5 s (docs/convergence.md).
  scene.integrator = IntegratorKind::kVerlet;
  scene.time_step = 5e-5;
  World w = build_world(scene);
  ASSERT_EQ(w.body_count(), 200);
  // 3 s: poured from the loose placement, the pile comes to rest. A grain leaving the box
  // would stop the run with a SimulationError.
  for (int k = 0; k < 60000; ++k) w.step(scene.gravity);
  const double ke_per_grain = w.kinetic_energy() / w.body_count();
  // At rest: less than the energy of a small grain moving at 1 mm/s.
  EXPECT_LT(ke_per_grain, 0.5 * 1.2e-4 * 1e-6);
  double top = 0.0;
  for (int i = 0; i < w.body_count(); ++i) {
    const Vec2 x = w.position(i);
    EXPECT_GT(x.x, 0.0);
    EXPECT_LT(x.x, 0.2);
    EXPECT_GT(x.y, 0.0);
    top = std::max(top, x.y);
  }
  // Grain area 0.0333 m^2 in a 0.2 m wide box at phi ~ 0.8: about 0.2 m high.
  EXPECT_GT(top, 0.15);
  EXPECT_LT(top, 0.26);
  const VolumeFraction phi = measure_volume_fraction(w, TestVolume{0.04, 0.04, 0.12});
  // Random bidisperse decagons pack at about 0.8 (the paper finds 0.81-0.82).
  EXPECT_GT(phi.phi, 0.74);
  EXPECT_LT(phi.phi, 0.88);
  EXPECT_NEAR(phi.phi, 0.5 * (phi.phi_left + phi.phi_right), 1e-12);
}

TEST(Reproducibility, SameSceneAndSeedGiveTheSameStateBitForBit) {
  const Scene scene = small_pile(20, 20, 0.12);
  World a = build_world(scene);
  World b = build_world(scene);
  for (int k = 0; k < 3000; ++k) {
    a.step(scene.gravity);
    b.step(scene.gravity);
  }
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(a.integrator_state().r[k], b.integrator_state().r[k]) << "derivative " << k;
  }
  Scene other = scene;
  other.seed = 8;
  World c = build_world(other);
  EXPECT_NE(a.integrator_state().r[0].size() > 0 ? c.position(0).x : 0.0, a.position(0).x);
}

// The field a SceneError of build_world names, or "" when the scene builds.
std::string refused_field(const Scene& scene) {
  try {
    (void)build_world(scene);
    return "";
  } catch (const SceneError& e) {
    return e.field();
  }
}

// check_scene (the server's check at submit) refuses what build_world refuses, naming the same
// field, without building the grains.
TEST(CheckScene, RefusesWhatBuildWorldRefuses) {
  auto check_field = [](const Scene& scene) {
    try {
      check_scene(scene);
      return std::string();
    } catch (const SceneError& e) {
      return e.field();
    }
  };
  std::vector<Scene> scenes;
  scenes.push_back(small_pile(5, 5, 0.1));  // fine
  Scene unstable = small_pile(5, 5, 0.1);
  unstable.time_step = 5e-5;  // gear6 at the paper's step
  scenes.push_back(unstable);
  Scene coarse = small_pile(5, 5, 0.1);
  coarse.integrator = IntegratorKind::kVerlet;
  coarse.time_step = 2e-4;
  scenes.push_back(coarse);
  Scene tall = small_pile(400, 400, 0.1);  // the loose placement rises above the side walls
  tall.box->wall_height = 0.2;
  scenes.push_back(tall);
  Scene stacked = small_pile(0, 0, 0.2);
  stacked.grains.clear();
  for (double x : {0.1, 0.101}) {
    BodySpec b;
    b.circumradius = 0.01;
    b.position = {x, 0.02};
    stacked.bodies.push_back(b);
  }
  scenes.push_back(stacked);
  const std::vector<std::string> expected = {"", "time_step", "time_step", "grains", "bodies[1]"};
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    EXPECT_EQ(check_field(scenes[k]), expected[k]) << "scene " << k;
    EXPECT_EQ(refused_field(scenes[k]), expected[k]) << "scene " << k;
  }
}

TEST(Bodies, ExactlyPlacedBodiesInsideEachOtherAreASceneErrorNamingTheLaterOne) {
  Scene scene = small_pile(0, 0, 0.2);
  scene.grains.clear();
  const double r = 0.01;
  for (double x : {0.05, 0.10, 0.15}) {
    BodySpec b;
    b.circumradius = r;
    b.position = {x, 0.02};
    scene.bodies.push_back(b);
  }
  EXPECT_EQ(refused_field(scene), "");
  // A light overlap (a configuration copied from a trace has them) is a contact, not an error.
  scene.bodies[2].position = {0.10 + 1.9 * r, 0.02};
  EXPECT_EQ(refused_field(scene), "");
  // On top of each other: the first step would stop the run; the scene is refused instead.
  scene.bodies[2].position = {0.10 + 0.2 * r, 0.02};
  EXPECT_EQ(refused_field(scene), "bodies[2]");
  try {
    (void)build_world(scene);
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("overlaps bodies[1]"), std::string::npos) << e.what();
  }
  // Half inside the floor.
  scene.bodies[2].position = {0.15, 0.0};
  EXPECT_EQ(refused_field(scene), "bodies[2]");
}

TEST(TimeStep, ATooLargeStepIsRefusedNamingTimeStepAndTheStepThatWouldDo) {
  Scene scene = small_pile(5, 5, 0.1);
  scene.integrator = IntegratorKind::kVerlet;
  scene.time_step = 2e-4;  // paper scene: t_c ~ 0.69 ms, 3.5 steps
  try {
    (void)build_world(scene);
    FAIL() << "expected SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "time_step");
    EXPECT_NE(std::string(e.what()).find("use at most 6.89e-05 s"), std::string::npos) << e.what();
  }
  scene.time_step = 5e-5;  // the paper's: about 14 steps per contact, stable with Verlet
  EXPECT_NO_THROW((void)build_world(scene));
  // Stiffer grains need a proportionally smaller step: E x 100 -> t_c / 10.
  scene.material.young_modulus = 1e5;
  EXPECT_THROW((void)build_world(scene), SceneError);
  scene.time_step = 5e-6;
  EXPECT_NO_THROW((void)build_world(scene));
}

TEST(TimeStep, Gear6AtThePapersStepIsRefusedAsUnstableWithTheWayOut) {
  // Measured: a 200-grain pile at 5e-5 s with gear6 never comes to rest (grains spin at
  // 30 rad/s inside it); at 1e-5 s it does (KE 1e-12 J). The check predicts the boundary.
  Scene scene = small_pile(5, 5, 0.1);
  scene.integrator = IntegratorKind::kGear6;
  scene.time_step = 5e-5;
  try {
    (void)build_world(scene);
    FAIL() << "expected SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "time_step");
    const std::string message = e.what();
    EXPECT_NE(message.find("unstable with integrator gear6"), std::string::npos) << message;
    EXPECT_NE(message.find("use at most 1.67e-05 s"), std::string::npos) << message;
    EXPECT_NE(message.find("verlet"), std::string::npos) << message;
  }
  scene.time_step = 1e-5;  // the paper's check value
  EXPECT_NO_THROW((void)build_world(scene));
}

TEST(TimeStep, AGrainOnAWallIsDampedFasterThanAmongGrainsAndTheCheckSaysSo) {
  // One shape: a grain pair's tangential mass is 1 / (2/m + 2 r^2/J), a wall pair's
  // 1 / (1/m + r^2/J), twice as large, so one wall contact damps the rotation sqrt(2) faster.
  WorldConfig c;
  World among_grains(c);
  World on_a_wall(c);
  const int s = among_grains.add_regular_shape(10, 0.00636);
  on_a_wall.add_regular_shape(10, 0.00636);
  on_a_wall.add_wall({-1.0, -0.05}, {1.0, 0.0});
  const GrainShape& g = among_grains.shapes()[static_cast<std::size_t>(s)];
  const double k_t = c.material.tangential_stiffness();
  const double r2_over_j = g.circumradius * g.circumradius / g.inertia;
  const double grain = std::sqrt(k_t / (2.0 / g.mass + 2.0 * r2_over_j)) * r2_over_j;
  EXPECT_NEAR(among_grains.largest_damping_rate(1).per_second, grain, 1e-9 * grain);
  EXPECT_NEAR(on_a_wall.largest_damping_rate(1).per_second, std::sqrt(2.0) * grain, 1e-9 * grain);
  EXPECT_NE(on_a_wall.largest_damping_rate(1).what.find("wall"), std::string::npos);
  // Six contacts, two of them walls (a grain in a corner): 4 + 2 sqrt(2) grain dampers.
  EXPECT_NEAR(on_a_wall.largest_damping_rate(6).per_second, (4.0 + 2.0 * std::sqrt(2.0)) * grain,
              1e-9 * grain);

  // The scene check at the edge: the small grains of the paper in a box, gear6.
  Scene scene = small_pile(0, 10, 0.1);
  scene.integrator = IntegratorKind::kGear6;
  World probe = build_world(scene, BuildOptions{true, false, std::nullopt});
  const double limit =
      kGear6DampingLimit / probe.largest_damping_rate(kStabilityContacts).per_second;
  scene.time_step = 0.99 * limit;
  EXPECT_NO_THROW((void)build_world(scene));
  scene.time_step = 1.01 * limit;
  EXPECT_THROW((void)build_world(scene), SceneError);
  // Without the walls' stronger dampers the check would have let this step through.
  const double grains_only = kGear6DampingLimit / (kStabilityContacts * grain);
  EXPECT_GT(grains_only, 1.01 * limit);
}

TEST(Placement, GrainsStartApartAndNeedRoom) {
  Scene scene = small_pile(300, 300, 0.2);
  World w = build_world(scene);
  std::vector<Vec2> vi;
  for (int i = 0; i < w.body_count(); ++i) {
    for (int j = i + 1; j < w.body_count(); ++j) {
      const double reach = w.shape(i).circumradius + w.shape(j).circumradius;
      EXPECT_GE(length(w.position(i) - w.position(j)), reach);
    }
  }
  scene.box->height = 0.3;  // far too low a lid for 600 grains
  try {
    (void)build_world(scene);
    FAIL() << "expected SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "grains");
  }
}

}  // namespace
}  // namespace edwards
