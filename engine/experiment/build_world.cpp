#include "engine/experiment/build_world.h"

#include <algorithm>
#include <sstream>

#include "engine/experiment/placement.h"
#include "engine/experiment/random.h"
#include "engine/geometry/overlap.h"

namespace edwards {

namespace {

WorldConfig world_config(const Scene& scene) {
  WorldConfig c;
  c.material.young_modulus = scene.material.young_modulus;
  c.material.friction = scene.material.friction;
  c.material.damping = scene.material.damping;
  c.density = scene.material.density;
  c.time_step = scene.time_step;
  c.integrator = scene.integrator;
  c.threads = scene.threads;
  return c;
}

void add_box(const BoxSpec& box, World& world) {
  const double w = box.width;
  const double t = box.wall_thickness;
  const double side_top = box.height ? *box.height : box.wall_height;
  world.add_wall({-t, -t}, {w + t, 0.0});                                       // floor
  world.add_wall({-t, 0.0}, {0.0, side_top});                                   // left
  world.add_wall({w, 0.0}, {w + t, side_top});                                  // right
  if (box.height) world.add_wall({-t, *box.height}, {w + t, *box.height + t});  // lid
  Container c;
  c.min_x = 0.0;
  c.max_x = w;
  c.min_y = 0.0;
  c.max_y = box.height ? *box.height : std::numeric_limits<double>::infinity();
  world.set_container(c);
}

// The first step would stop a run whose exactly placed bodies overlap deeper than the engine
// allows; that is an error of the scene, named by its key.
void check_bodies_apart(const World& world, std::size_t bodies) {
  const double limit = world.config().max_overlap_fraction;
  std::vector<Vec2> p;
  std::vector<Vec2> q;
  auto refuse = [&](std::size_t k, const std::string& other, double area, double allowed) {
    std::ostringstream m;
    m.precision(3);
    m << "overlaps " << other << " by " << area << " m^2, more than the " << 100.0 * limit
      << " % of the smaller grain's area (" << allowed << " m^2) the contact law allows";
    throw SceneError("bodies[" + std::to_string(k) + "]", m.str());
  };
  for (std::size_t j = 0; j < bodies; ++j) {
    const int bj = static_cast<int>(j);
    world.body_vertices(bj, q);
    for (std::size_t i = 0; i < j; ++i) {
      const int bi = static_cast<int>(i);
      const double reach = world.shape(bi).circumradius + world.shape(bj).circumradius;
      const Vec2 d = world.position(bj) - world.position(bi);
      if (dot(d, d) >= reach * reach) continue;
      world.body_vertices(bi, p);
      const double area = convex_overlap(p, q).area;
      const double allowed = limit * std::min(world.shape(bi).area, world.shape(bj).area);
      if (area > allowed) refuse(j, "bodies[" + std::to_string(i) + "]", area, allowed);
    }
    for (const Wall& wall : world.walls()) {
      const double area = convex_overlap(wall.vertices, q).area;
      const double allowed = limit * world.shape(bj).area;
      if (area > allowed) refuse(j, "a wall of the box", area, allowed);
    }
  }
}

}  // namespace

void check_time_step(const Scene& scene, const World& world, const BuildOptions& options) {
  const World::ContactTime t = world.shortest_contact_time();
  const double steps = t.seconds / scene.time_step;
  if (options.check_steps_per_contact && steps < kMinStepsPerContact) {
    std::ostringstream m;
    m.precision(3);
    m << "time step " << scene.time_step << " s resolves the shortest contact (" << t.pair
      << ", t_c = " << t.seconds << " s) with only " << steps << " steps; use at most "
      << t.seconds / kMinStepsPerContact << " s (" << kMinStepsPerContact << " steps per contact)";
    throw SceneError("time_step", m.str());
  }
  if (!options.check_stability) return;
  const World::DampingRate rate = world.largest_damping_rate(kStabilityContacts);
  const bool gear = scene.integrator == IntegratorKind::kGear6;
  const double limit = gear ? kGear6DampingLimit : kVerletDampingLimit;
  if (rate.per_second * scene.time_step > limit) {
    std::ostringstream m;
    m.precision(3);
    m << "time step " << scene.time_step << " s is unstable with integrator "
      << (gear ? "gear6" : "verlet") << ": " << rate.what << " is damped at " << rate.per_second
      << " 1/s, and " << (gear ? "gear6" : "verlet") << " damps stably only while rate x "
      << "time_step < " << limit << "; use at most " << limit / rate.per_second << " s";
    if (gear) {
      m << ", or integrator \"verlet\" (stable up to " << kVerletDampingLimit / rate.per_second
        << " s)";
    }
    throw SceneError("time_step", m.str());
  }
}

World build_world(const Scene& scene, const BuildOptions& options) {
  WorldConfig config = world_config(scene);
  if (options.broad_phase_margin_fraction) {
    config.broad_phase_margin_fraction = *options.broad_phase_margin_fraction;
  }
  World world(config);
  if (scene.box) add_box(*scene.box, world);
  Random random(scene.seed);
  std::vector<BodySpec> all = scene.bodies;
  std::vector<BodySpec> placed = place_grains(scene, random);
  all.insert(all.end(), placed.begin(), placed.end());
  for (const BodySpec& b : all) {
    const int shape = world.add_regular_shape(b.sides, b.circumradius);
    world.add_body(shape, b.position, b.angle, b.velocity, b.omega);
  }
  check_bodies_apart(world, scene.bodies.size());
  check_time_step(scene, world, options);
  return world;
}

void check_scene(const Scene& scene, const BuildOptions& options) {
  WorldConfig config = world_config(scene);
  config.threads = 1;  // nothing is stepped
  World world(config);
  if (scene.box) add_box(*scene.box, world);
  for (const BodySpec& b : scene.bodies) {
    world.add_body(world.add_regular_shape(b.sides, b.circumradius), b.position, b.angle,
                   b.velocity, b.omega);
  }
  // The placement's own checks (the grains fit the box); the time-step checks need only the
  // grains' shapes.
  Random random(scene.seed);
  (void)place_grains(scene, random);
  for (const GrainGroup& g : scene.grains) world.add_regular_shape(g.sides, g.circumradius);
  check_bodies_apart(world, scene.bodies.size());
  check_time_step(scene, world, options);
}

TestVolume test_volume_of(const Scene& scene) {
  if (scene.measure.test_volume) return *scene.measure.test_volume;
  double diameter = 0.0;
  for (const GrainGroup& g : scene.grains) diameter = std::max(diameter, 2.0 * g.circumradius);
  for (const BodySpec& b : scene.bodies) diameter = std::max(diameter, 2.0 * b.circumradius);
  const double width = scene.box ? scene.box->width : 0.0;
  TestVolume v;
  v.size = std::min(0.4, width - 4.0 * diameter);
  v.x = 0.5 * (width - v.size);
  v.y = 2.0 * diameter;
  return v;
}

}  // namespace edwards
