#pragma once

#include <vector>

#include "engine/experiment/random.h"
#include "engine/experiment/scene.h"

namespace edwards {

// Places the scene's `grains` groups in a loose random arrangement above the floor (and above
// any exactly placed `bodies`): a hexagonal lattice of pitch 2.1 r_max, filled row by row from
// the bottom with the grains in random order, each jittered inside its cell and turned to a
// random angle. Circumcircles never overlap, so neither do the grains. Throws SceneError
// ("grains") if they do not fit below the lid or the side walls.
std::vector<BodySpec> place_grains(const Scene& scene, Random& random);

}  // namespace edwards
