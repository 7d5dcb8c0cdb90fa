// proto/tap_convert: a measured tap through edwards.v1.Tap and back, every field.
#include <gtest/gtest.h>

#include "proto/tap_convert.h"

namespace edwards {
namespace {

TapRecord full_tap() {
  TapRecord t;
  t.tap = 7;
  t.phi = 0.8123456789012345;
  t.phi_left = 0.81;
  t.phi_right = 0.82;
  t.kinetic_energy = 1.5e-9;
  t.at_rest = true;
  t.stress = std::array<double, 4>{0.1, -0.2, -0.25, 0.4};
  t.segregation = SegregationProfile{{0.01, 0.02}, {3, 5}, {1, 4}};
  t.time = 3.5;
  t.steps = 12345678901234ULL;
  t.relaxation_time = 0.42;
  return t;
}

void expect_same(const TapRecord& a, const TapRecord& b) {
  EXPECT_EQ(a.tap, b.tap);
  EXPECT_EQ(a.phi, b.phi);
  EXPECT_EQ(a.phi_left, b.phi_left);
  EXPECT_EQ(a.phi_right, b.phi_right);
  EXPECT_EQ(a.kinetic_energy, b.kinetic_energy);
  EXPECT_EQ(a.at_rest, b.at_rest);
  EXPECT_EQ(a.stress, b.stress);
  ASSERT_EQ(a.segregation.has_value(), b.segregation.has_value());
  if (a.segregation) {
    EXPECT_EQ(a.segregation->heights, b.segregation->heights);
    EXPECT_EQ(a.segregation->small_below, b.segregation->small_below);
    EXPECT_EQ(a.segregation->large_below, b.segregation->large_below);
  }
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.relaxation_time, b.relaxation_time);
}

TEST(TapConvert, EveryFieldRoundTrips) {
  const TapRecord t = full_tap();
  v1::Tap message;
  convert::to_proto(t, &message);
  EXPECT_TRUE(message.has_stress());
  EXPECT_EQ(message.stress().syx(), -0.25);
  EXPECT_EQ(message.segregation().large_below(1), 4);
  EXPECT_EQ(message.steps(), 12345678901234LL);
  expect_same(convert::to_record(message), t);
}

TEST(TapConvert, AbsentStressAndSegregationStayAbsent) {
  TapRecord t = full_tap();
  t.stress.reset();
  t.segregation.reset();
  v1::Tap message;
  convert::to_proto(t, &message);
  EXPECT_FALSE(message.has_stress());
  EXPECT_FALSE(message.has_segregation());
  expect_same(convert::to_record(message), t);
}

}  // namespace
}  // namespace edwards
