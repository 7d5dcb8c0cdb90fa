#pragma once

#include "engine/dynamics/world.h"
#include "engine/experiment/scene.h"

namespace edwards {

// Fewest time steps per shortest contact that the engine accepts.
inline constexpr double kMinStepsPerContact = 10.0;

// Builds the world of a scene: walls of the box, exactly placed bodies, then the grains placed
// from the seed (body ids in that order). Refuses (SceneError "time_step") a time step that
// resolves the shortest contact with fewer than kMinStepsPerContact steps, saying which time
// step would do.
World build_world(const Scene& scene);

// The scene's test square, or the default one: centred between the side walls, lower edge two
// largest grain diameters above the floor, edge min(0.4 m, width - 4 diameters).
TestVolume test_volume_of(const Scene& scene);

}  // namespace edwards
