#pragma once

#include "engine/experiment/scene.h"

namespace edwards {

// Gravity during a tap as a function of the tap clock: the time since the current tap began
// (docs/running.md; not t mod T, so adaptive settling does not shift it).
//   negative_g (paper eq. for g(t), docs/physics.md, decision 2): while t < pulse_duration an
//     upward acceleration of magnitude pulse_accel, opposite to the rest gravity; then rest
//     gravity.
//   rotating_g (decision 3): during one full turn, t < 2 pi / omega, the rest gravity turned
//     counter-clockwise by omega t (from -e_y towards +e_x: sin(wt) e_x - cos(wt) e_y); then
//     rest gravity.
Vec2 protocol_gravity(const ProtocolSpec& protocol, Vec2 rest_gravity, double tap_time);

// Length of the excitation: the pulse, or one turn.
double excitation_duration(const ProtocolSpec& protocol);

// Fixed length of one tap: `period` (negative_g), or one turn plus `rest` (rotating_g).
double tap_period(const ProtocolSpec& protocol);

}  // namespace edwards
