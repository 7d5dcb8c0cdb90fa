// The vertex update's sin_cos against long-double libm.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "engine/geometry/sin_cos.h"

namespace edwards {
namespace {

// Error in units of the last place of the true value.
double ulps(double got, long double exact) {
  const double e = static_cast<double>(exact);
  const double ulp = std::nextafter(std::abs(e), HUGE_VAL) - std::abs(e);
  return static_cast<double>(std::abs(static_cast<long double>(got) - exact) / ulp);
}

TEST(SinCos, WithinThreeUlpsOfTheTrueValuesAcrossTheRangeAGrainTurns) {
  std::mt19937_64 rng(3);
  double worst = 0.0;
  for (double range : {0.8, 4.0, 1e3, 7.9e5}) {
    std::uniform_real_distribution<double> angle(-range, range);
    for (int k = 0; k < 200000; ++k) {
      const double a = angle(rng);
      double s = 0.0;
      double c = 0.0;
      sin_cos(a, s, c);
      worst = std::max({worst, ulps(s, sinl(a)), ulps(c, cosl(a))});
    }
  }
  // fdlibm's kernels are within 1 ulp; the reduction without a tail adds up to ~1.5 far out.
  EXPECT_LT(worst, 3.0);
  std::printf("sin_cos: worst %.2f ulp\n", worst);
}

TEST(SinCos, ExactAtZeroAndLibmBeyondItsRange) {
  double s = 1.0;
  double c = 0.0;
  sin_cos(0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
  sin_cos(1e7, s, c);
  EXPECT_EQ(s, std::sin(1e7));
  EXPECT_EQ(c, std::cos(1e7));
  sin_cos(std::numeric_limits<double>::quiet_NaN(), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

// The vertex update turns two bodies at a time: each lane must give sin_cos's bits exactly, in
// every quadrant, at the range's edge and beyond it (where both lanes go to sin_cos).
TEST(SinCos, TwoLanesGiveTheBitsOfOne) {
  std::mt19937_64 rng(11);
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  std::vector<double> angles = {0.0,
                                -0.0,
                                8.0e5,
                                -8.0e5,
                                std::nextafter(8.0e5, 0.0),
                                1e7,
                                HUGE_VAL,
                                std::numeric_limits<double>::quiet_NaN(),
                                1e-300,
                                5e-324};
  for (int q = -8; q <= 8; ++q) {
    const double edge = q * (std::numbers::pi / 4);
    angles.insert(angles.end(),
                  {edge, std::nextafter(edge, HUGE_VAL), std::nextafter(edge, -HUGE_VAL)});
  }
  for (double range : {0.8, 4.0, 1e3, 7.9e5, 9e5}) {
    std::uniform_real_distribution<double> angle(-range, range);
    for (int k = 0; k < 200000; ++k) angles.push_back(angle(rng));
  }
  for (std::size_t k = 0; k + 1 < angles.size(); ++k) {
    double s[2];
    double c[2];
    sin_cos_2(angles[k], angles[k + 1], s, c);
    for (int lane = 0; lane < 2; ++lane) {
      double s1 = 0.0;
      double c1 = 0.0;
      sin_cos(angles[k + lane], s1, c1);
      ASSERT_EQ(bits(s[lane]), bits(s1)) << angles[k + lane];
      ASSERT_EQ(bits(c[lane]), bits(c1)) << angles[k + lane];
    }
  }
}

}  // namespace
}  // namespace edwards
