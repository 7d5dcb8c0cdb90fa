#pragma once

#include <string>

#include "engine/dynamics/world.h"

namespace edwards {

// Writes the current state of `world` as a VTK XML PolyData file (.vtp, ASCII) for ParaView.
// One piece; its cells are, in VTK's cell-data order, first the Lines, then the Polys:
//   Lines: one per touching contact, a polyline from the centre of i through the contact point
//          to the centre of j (for a wall contact it ends at the contact point);
//   Polys: the grains (body ids 0..n-1, in order), then the walls.
// Cell arrays, one value per cell (0 where a field does not apply):
//   id (body id, wall index for a wall, -1 for a contact), is_wall, is_contact, circumradius,
//   sides, velocity (3), angular_velocity, normal_force, tangential_force, force (3, the force
//   on i: -F_perp n - F_par perp(n)).
// The simulated time is the field `TimeValue`. Throws std::runtime_error naming the path.
void write_vtk_snapshot(const World& world, const std::string& path);

}  // namespace edwards
