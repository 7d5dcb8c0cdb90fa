#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/experiment/protocol.h"

namespace edwards {
namespace {

ProtocolSpec negative_g() {
  ProtocolSpec p;
  p.kind = ProtocolKind::kNegativeG;
  p.pulse_accel = 20.0;
  p.pulse_duration = 0.1;
  p.period = 3.0;
  p.taps = 1;
  return p;
}

ProtocolSpec rotating_g(double frequency) {
  ProtocolSpec p;
  p.kind = ProtocolKind::kRotatingG;
  p.omega = 2.0 * std::numbers::pi * frequency;
  p.rest = 3.0;
  p.taps = 1;
  return p;
}

TEST(Protocol, NegativeGPushesUpwardDuringThePulseOnly) {
  const ProtocolSpec p = negative_g();
  const Vec2 rest{0.0, -9.81};
  for (double t : {0.0, 0.05, 0.0999}) {
    const Vec2 g = protocol_gravity(p, rest, t);
    EXPECT_DOUBLE_EQ(g.x, 0.0);
    EXPECT_DOUBLE_EQ(g.y, 20.0) << t;
  }
  for (double t : {0.1, 0.5, 2.99}) {
    const Vec2 g = protocol_gravity(p, rest, t);
    EXPECT_DOUBLE_EQ(g.y, -9.81) << t;
  }
  EXPECT_DOUBLE_EQ(excitation_duration(p), 0.1);
  EXPECT_DOUBLE_EQ(tap_period(p), 3.0);
}

TEST(Protocol, NegativeGPulseOpposesATiltedRestGravity) {
  const ProtocolSpec p = negative_g();
  const Vec2 g = protocol_gravity(p, {3.0, -4.0}, 0.01);
  EXPECT_NEAR(g.x, -12.0, 1e-12);
  EXPECT_NEAR(g.y, 16.0, 1e-12);
}

TEST(Protocol, RotatingGTurnsOnceCounterClockwiseThenRests) {
  const ProtocolSpec p = rotating_g(0.5);  // omega = pi: one turn in 2 s
  const Vec2 rest{0.0, -9.81};
  EXPECT_DOUBLE_EQ(excitation_duration(p), 2.0);
  EXPECT_DOUBLE_EQ(tap_period(p), 5.0);
  for (double t : {0.0, 0.3, 0.5, 1.0, 1.7}) {
    const Vec2 g = protocol_gravity(p, rest, t);
    // The paper: g(t) = 9.81 (sin(wt) e_x - cos(wt) e_y).
    EXPECT_NEAR(g.x, 9.81 * std::sin(std::numbers::pi * t), 1e-12) << t;
    EXPECT_NEAR(g.y, -9.81 * std::cos(std::numbers::pi * t), 1e-12) << t;
  }
  const Vec2 after = protocol_gravity(p, rest, 2.0);
  EXPECT_DOUBLE_EQ(after.x, 0.0);
  EXPECT_DOUBLE_EQ(after.y, -9.81);
}

TEST(Protocol, RotatingGClockwiseIsTheMirrorImage) {
  ProtocolSpec p = rotating_g(0.5);
  const Vec2 rest{0.0, -9.81};
  ProtocolSpec mirrored = p;
  mirrored.clockwise = true;
  for (double t : {0.0, 0.3, 0.5, 1.0, 1.7, 2.5}) {
    const Vec2 g = protocol_gravity(p, rest, t);
    const Vec2 m = protocol_gravity(mirrored, rest, t);
    EXPECT_EQ(m.x, -g.x) << t;  // exactly: only the sine's sign differs
    EXPECT_EQ(m.y, g.y) << t;
  }
  EXPECT_LT(protocol_gravity(mirrored, rest, 0.5).x, 0.0);  // a quarter turn: g towards -x
}

}  // namespace
}  // namespace edwards
