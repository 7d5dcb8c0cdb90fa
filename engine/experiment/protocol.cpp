#include "engine/experiment/protocol.h"

#include <cmath>
#include <numbers>

namespace edwards {

double excitation_duration(const ProtocolSpec& protocol) {
  switch (protocol.kind) {
    case ProtocolKind::kNegativeG:
      return protocol.pulse_duration;
    case ProtocolKind::kRotatingG:
      return 2.0 * std::numbers::pi / protocol.omega;
    case ProtocolKind::kNone:
      break;
  }
  return 0.0;
}

double tap_period(const ProtocolSpec& protocol) {
  switch (protocol.kind) {
    case ProtocolKind::kNegativeG:
      return protocol.period;
    case ProtocolKind::kRotatingG:
      return excitation_duration(protocol) + protocol.rest;
    case ProtocolKind::kNone:
      break;
  }
  return protocol.duration;
}

Vec2 protocol_gravity(const ProtocolSpec& protocol, Vec2 rest_gravity, double tap_time) {
  if (tap_time >= excitation_duration(protocol)) return rest_gravity;
  switch (protocol.kind) {
    case ProtocolKind::kNegativeG: {
      const double g = length(rest_gravity);
      // Upward: against the rest gravity; straight up if the scene has none.
      const Vec2 up = g > 0.0 ? (-1.0 / g) * rest_gravity : Vec2{0.0, 1.0};
      return protocol.pulse_accel * up;
    }
    case ProtocolKind::kRotatingG: {
      const double a = protocol.omega * tap_time;
      return rotate(rest_gravity, std::cos(a), protocol.clockwise ? -std::sin(a) : std::sin(a));
    }
    case ProtocolKind::kNone:
      break;
  }
  return rest_gravity;
}

}  // namespace edwards
