// The vertex update's sin_cos against long-double libm.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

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

}  // namespace
}  // namespace edwards
