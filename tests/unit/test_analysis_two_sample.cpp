#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/analysis/two_sample.h"
#include "random_series.h"

namespace edwards::analysis {
namespace {

using test_support::ar1_sample;
using test_support::gaussian_sample;

// Tabulated values of the Kolmogorov distribution (e.g. Smirnov 1948; the 5 % and 1 %
// critical values 1.358 and 1.628 of every statistics table), to 4 digits.
TEST(TwoSample, KolmogorovSurvivalMatchesItsTable) {
  EXPECT_NEAR(kolmogorov_survival(0.5), 0.9639, 1e-4);
  EXPECT_NEAR(kolmogorov_survival(1.0), 0.2700, 1e-4);
  EXPECT_NEAR(kolmogorov_survival(1.358), 0.0500, 2e-4);
  EXPECT_NEAR(kolmogorov_survival(1.628), 0.0100, 1e-4);
  EXPECT_NEAR(kolmogorov_survival(2.0), 6.71e-4, 1e-6);
  EXPECT_EQ(kolmogorov_survival(0.0), 1.0);
  EXPECT_NEAR(kolmogorov_survival(0.1), 1.0, 1e-15);
  // The two forms meet at 1.18 without a step.
  EXPECT_NEAR(kolmogorov_survival(1.18 - 1e-12), kolmogorov_survival(1.18), 1e-10);
}

TEST(TwoSample, KolmogorovSmirnovDistanceByHand) {
  // ECDF differences at 1, 1.5, 2, 2.5, 3: 1/3, 1/12, 5/12, 1/6, 1/2.
  EXPECT_DOUBLE_EQ(kolmogorov_smirnov_distance(std::vector<double>{3, 1, 2},
                                               std::vector<double>{4.5, 1.5, 3.5, 2.5}),
                   0.5);
  // Ties across the samples are taken together: identical samples are at distance 0.
  const std::vector<double> x{1, 1, 2, 2, 3};
  EXPECT_EQ(kolmogorov_smirnov_distance(x, x), 0.0);
}

TEST(TwoSample, RejectsShortAndConstantSeriesNamingWhich) {
  std::mt19937_64 rng(1);
  const std::vector<double> ok = gaussian_sample(50, 0.8, 0.01, rng);
  const std::vector<double> short_series(19, 0.8);
  const std::vector<double> constant(50, 0.8);
  try {
    compare_two_samples(ok, short_series);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the second series: 19 taps"), std::string::npos);
  }
  EXPECT_THROW(compare_two_samples(constant, ok), std::invalid_argument);
}

// Under the hypothesis (same distribution), each test rejects at 5 % about 5 % of the time:
// 600 pairs give the rate to ±0.9 % (one binomial standard deviation), so [3 %, 7.5 %] is
// more than two of them. The shape test may be below (conservative, fitted parameters).
TEST(TwoSample, RejectsAtItsLevelUnderTheHypothesis) {
  std::mt19937_64 rng(5);
  constexpr int kTrials = 600;
  int mean_rejections = 0;
  int variance_rejections = 0;
  int shape_rejections = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const TwoSampleComparison c = compare_two_samples(gaussian_sample(300, 0.82, 0.003, rng),
                                                      gaussian_sample(250, 0.82, 0.003, rng));
    mean_rejections += c.mean.p_value < 0.05;
    variance_rejections += c.variance.p_value < 0.05;
    shape_rejections += c.shape.p_value < 0.05;
  }
  EXPECT_GE(mean_rejections, kTrials * 3 / 100);
  EXPECT_LE(mean_rejections, kTrials * 75 / 1000);
  EXPECT_GE(variance_rejections, kTrials * 3 / 100);
  EXPECT_LE(variance_rejections, kTrials * 75 / 1000);
  EXPECT_LE(shape_rejections, kTrials * 75 / 1000);
}

// Correlated taps (ρ = 0.5, τ_int = 1.5): with n_eff the mean test keeps its level; a test on n
// would reject about 17 % of the time (its standard error too small by √3). The band is wider
// than above because τ_int itself is estimated from each series.
TEST(TwoSample, KeepsItsLevelForCorrelatedTaps) {
  std::mt19937_64 rng(9);
  constexpr int kTrials = 400;
  int rejections = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const TwoSampleComparison c =
        compare_two_samples(ar1_sample(500, 0.5, rng), ar1_sample(500, 0.5, rng));
    rejections += c.mean.p_value < 0.05;
  }
  EXPECT_GE(rejections, kTrials * 2 / 100);
  EXPECT_LE(rejections, kTrials * 10 / 100);
}

// Power where the paper's check needs it: a shift of 0.3 σ in the mean (t ≈ 3.5 at 300 taps),
// a width 1.3 times larger (ln F ≈ 0.52 against its error 0.12), and a skewed shape with the
// same mean and width (standardised exponential against normal: D ≈ 0.16, λ ≈ 2) are each
// found in at least 90 % of 100 trials, while the other two tests stay near their level.
TEST(TwoSample, FindsAShiftAWidthAndAShapeEachByItsOwnTest) {
  std::mt19937_64 rng(13);
  std::exponential_distribution<double> exponential(1.0);
  constexpr int kTrials = 100;
  int shift_found = 0;
  int width_found = 0;
  int shape_found = 0;
  int shape_false = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const std::vector<double> base = gaussian_sample(300, 0.0, 1.0, rng);
    shift_found +=
        compare_two_samples(base, gaussian_sample(300, 0.3, 1.0, rng)).mean.p_value < 0.05;
    width_found +=
        compare_two_samples(base, gaussian_sample(300, 0.0, 1.3, rng)).variance.p_value < 0.05;
    std::vector<double> skewed(300);
    for (double& v : skewed) v = exponential(rng) - 1.0;  // mean 0, variance 1
    const TwoSampleComparison c = compare_two_samples(base, skewed);
    shape_found += c.shape.p_value < 0.05;
    shape_false += c.mean.p_value < 0.05;
  }
  EXPECT_GE(shift_found, 90);
  EXPECT_GE(width_found, 90);
  EXPECT_GE(shape_found, 90);
  EXPECT_LE(shape_false, 15);
}

}  // namespace
}  // namespace edwards::analysis
