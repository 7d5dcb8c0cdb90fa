#pragma once

#include <optional>

#include "engine/dynamics/world.h"
#include "engine/experiment/scene.h"

namespace edwards {

// Fewest time steps per shortest contact that the engine accepts.
inline constexpr double kMinStepsPerContact = 10.0;

// Explicit integrators damp stably only while (damping rate) x dt stays below a limit, measured
// on x'' = -lambda x' - w^2 x (docs/convergence.md): Gear6 (predict-evaluate-correct, 3/16)
// 0.164 for small w dt, velocity Verlet 1.0.
inline constexpr double kGear6DampingLimit = 0.164;
inline constexpr double kVerletDampingLimit = 1.0;
// Contacts per grain assumed in that check: a small grain caged by six neighbours.
inline constexpr int kStabilityContacts = 6;

// Which time-step checks build_world applies. The default refuses both failures; a convergence
// study turns the stability check off to show what an unstable combination does. Also engine
// settings that change no result, only the speed (for tests and benchmarks).
struct BuildOptions {
  bool check_steps_per_contact = true;
  bool check_stability = true;
  // WorldConfig::broad_phase_margin_fraction instead of its default.
  std::optional<double> broad_phase_margin_fraction;
};

// Builds the world of a scene: walls of the box, exactly placed bodies, then the grains placed
// from the seed (body ids in that order). Refuses (SceneError "time_step") a time step that
// resolves the shortest contact with fewer than kMinStepsPerContact steps, or that the chosen
// integrator cannot damp stably, saying which time step would do (each as `options` asks).
World build_world(const Scene& scene, const BuildOptions& options = {});

// Refuses (SceneError) what build_world would refuse — grains that do not fit the box,
// overlapping explicit bodies, the time step — without building the world's grains: for a
// server that accepts a scene now and builds its world once, later, in a worker.
void check_scene(const Scene& scene, const BuildOptions& options = {});

// The checks of build_world on an already built world of `scene`.
void check_time_step(const Scene& scene, const World& world, const BuildOptions& options = {});

// The scene's test square, or the default one: centred between the side walls, lower edge two
// largest grain diameters above the floor, edge min(0.4 m, width - 4 diameters).
TestVolume test_volume_of(const Scene& scene);

}  // namespace edwards
