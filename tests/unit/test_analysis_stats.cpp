#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "engine/analysis/stats.h"
#include "random_series.h"

namespace edwards::analysis {
namespace {

using test_support::ar1_sample;
using test_support::gaussian_sample;

TEST(AnalysisStats, MeanAndStdMatchDirectFormulas) {
  const std::vector<double> x{1.0, 2.0, 4.0, 7.0};
  EXPECT_DOUBLE_EQ(mean(x), 3.5);
  EXPECT_NEAR(standard_deviation(x), std::sqrt((6.25 + 2.25 + 0.25 + 12.25) / 3.0), 1e-15);
}

TEST(AnalysisStats, TextbookIntervalsUseTabulatedQuantiles) {
  // t_{0.975, 9} = 2.262157, χ²_{0.025, 9} = 2.700389, χ²_{0.975, 9} = 19.022768.
  const Interval m = mean_ci95(0.0, 1.0, 10.0);
  EXPECT_NEAR(m.hi, 2.262157 / std::sqrt(10.0), 1e-6);
  const Interval s = std_ci95(1.0, 10.0);
  EXPECT_NEAR(s.lo, std::sqrt(9.0 / 19.022768), 1e-6);
  EXPECT_NEAR(s.hi, std::sqrt(9.0 / 2.700389), 1e-6);
}

// 4000 Gaussian samples of 30: both textbook intervals must cover the truth in 95 % of
// them. Binomial standard error of the coverage: sqrt(0.95·0.05/4000) = 0.34 %; tolerance
// ±1.2 % (3.5 standard errors).
TEST(AnalysisStats, TextbookIntervalsCoverNinetyFivePercentOfGaussianSamples) {
  std::mt19937_64 rng(20240601);
  const int trials = 4000;
  int mean_hits = 0;
  int std_hits = 0;
  for (int t = 0; t < trials; ++t) {
    const auto x = gaussian_sample(30, 0.818, 0.003, rng);
    const double m = mean(x);
    const double s = standard_deviation(x);
    const Interval mi = mean_ci95(m, s, 30.0);
    const Interval si = std_ci95(s, 30.0);
    mean_hits += (mi.lo <= 0.818 && 0.818 <= mi.hi) ? 1 : 0;
    std_hits += (si.lo <= 0.003 && 0.003 <= si.hi) ? 1 : 0;
  }
  EXPECT_NEAR(mean_hits / static_cast<double>(trials), 0.95, 0.012);
  EXPECT_NEAR(std_hits / static_cast<double>(trials), 0.95, 0.012);
}

TEST(AnalysisStats, IntegratedAutocorrelationTimeOfIndependentTapsIsOneHalf) {
  std::mt19937_64 rng(7);
  const auto x = gaussian_sample(20000, 0.0, 1.0, rng);
  EXPECT_NEAR(integrated_autocorrelation_time(x), 0.5, 0.05);
}

// AR(1) with ρ = 0.8: τ_int = 4.5 exactly. Sokal's estimate of the statistical error of
// τ with window M ≈ 6τ is τ sqrt(2(2M+1)/n) ≈ 7 % at n = 20000; tolerance 20 %.
TEST(AnalysisStats, IntegratedAutocorrelationTimeOfAr1MatchesClosedForm) {
  std::mt19937_64 rng(11);
  const auto x = ar1_sample(20000, 0.8, rng);
  EXPECT_NEAR(integrated_autocorrelation_time(x), 4.5, 0.2 * 4.5);
  std::vector<double> sq(x.size());
  const double m = mean(x);
  for (std::size_t i = 0; i < x.size(); ++i) sq[i] = (x[i] - m) * (x[i] - m);
  // For a Gaussian AR(1) corr(x_t², x_{t+k}²) = ρ^{2k}: τ = (1 + ρ²)/(2 (1 - ρ²)) = 2.28.
  EXPECT_NEAR(integrated_autocorrelation_time(sq), 2.2778, 0.25 * 2.2778);
}

// 600 AR(1) series (ρ = 0.8, n = 1000): the corrected intervals cover the truth in about
// 95 % (binomial s.e. 0.9 %; the window estimate of τ is biased low by a few % at this n,
// so the band is [0.90, 0.985]); the textbook ones, which assume independent taps, only
// in about 2Φ(1.96/3) - 1 = 49 % for the mean.
TEST(AnalysisStats, AutocorrelationCorrectedIntervalsCoverAr1Series) {
  std::mt19937_64 rng(99);
  const int trials = 600;
  int mean_hits = 0, std_hits = 0, mean_hits_textbook = 0;
  for (int t = 0; t < trials; ++t) {
    const auto x = ar1_sample(1000, 0.8, rng);
    const SeriesStatistics s = series_statistics(x);
    mean_hits += (s.mean_ci95_autocorr.lo <= 0.0 && 0.0 <= s.mean_ci95_autocorr.hi) ? 1 : 0;
    std_hits += (s.std_ci95_autocorr.lo <= 1.0 && 1.0 <= s.std_ci95_autocorr.hi) ? 1 : 0;
    mean_hits_textbook += (s.mean_ci95.lo <= 0.0 && 0.0 <= s.mean_ci95.hi) ? 1 : 0;
  }
  const double c_mean = mean_hits / static_cast<double>(trials);
  const double c_std = std_hits / static_cast<double>(trials);
  const double c_textbook = mean_hits_textbook / static_cast<double>(trials);
  EXPECT_GT(c_mean, 0.90);
  EXPECT_LT(c_mean, 0.985);
  EXPECT_GT(c_std, 0.90);
  EXPECT_LT(c_std, 0.985);
  EXPECT_NEAR(c_textbook, 0.49, 0.06);
}

// Blocking on independent taps: the plateau is (nearly) at once and the error is s/sqrt(n);
// on AR(1) with ρ = 0.8 (τ = 4.5, so the true error is sqrt(2τ/n) = sqrt(9/n)) the plateau
// needs blocks much longer than τ. At the chosen level (n/2^k ≈ 300 blocks) the estimate
// has a sampling error of about 4 % and a bias of about -40/(9·2^k) in the variance
// (AR(1): Var of a block mean = (2τ - 2ρ(1 - ρ^B)/(B(1 - ρ)²)) σ²/B): tolerance 12 %.
TEST(AnalysisStats, BlockingFindsThePlateauOfAr1AndIndependentTaps) {
  std::mt19937_64 rng(3);
  const auto white = gaussian_sample(20000, 0.0, 1.0, rng);
  const BlockingEstimate w = blocking_standard_error(white);
  EXPECT_TRUE(w.plateau);
  EXPECT_LE(w.level, 2);
  EXPECT_NEAR(w.stderr_mean * std::sqrt(20000.0), 1.0, 0.06);
  const auto x = ar1_sample(20000, 0.8, rng);
  const BlockingEstimate b = blocking_standard_error(x);
  EXPECT_TRUE(b.plateau);
  EXPECT_GE(b.block_length, 16u);  // longer than a few τ
  EXPECT_GE(b.blocks, kMinBlocks);
  EXPECT_NEAR(b.stderr_mean / std::sqrt(9.0 / 20000.0), 1.0, 0.12);
  // Level 0 is the textbook error, 3 times too small here.
  EXPECT_NEAR(b.stderr_by_level.front() / std::sqrt(1.0 / 20000.0), 1.0, 0.05);
  EXPECT_EQ(b.stderr_by_level.size(), 11u);  // 20000 / 2^10 = 19 blocks >= 16
}

// A series too short to block: level 0 only, no plateau claimed unless level 0 is one.
TEST(AnalysisStats, BlockingOfAShortSeriesStaysAtLevelZero) {
  const std::vector<double> x{1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0};
  const BlockingEstimate b = blocking_standard_error(x);
  EXPECT_EQ(b.level, 0);
  EXPECT_FALSE(b.plateau);  // a ramp: lag-1 autocorrelation 0.7
  EXPECT_NEAR(b.stderr_mean, standard_deviation(x) / std::sqrt(10.0), 1e-15);
}

// Coverage of the blocking intervals on 500 AR(1) series (ρ = 0.8, n = 2000; binomial s.e.
// 1 %). Blocking stops at 16–32 taps per block here, where the AR(1) formula above gives a
// variance bias of -7 to -14 %, so coverage is a little below 95 %: band [0.88, 0.98].
TEST(AnalysisStats, BlockingIntervalsCoverAr1Series) {
  std::mt19937_64 rng(123);
  const int trials = 500;
  int mean_hits = 0, std_hits = 0;
  for (int t = 0; t < trials; ++t) {
    const auto x = ar1_sample(2000, 0.8, rng);
    const SeriesStatistics s = series_statistics(x);
    mean_hits += (s.mean_ci95_blocking.lo <= 0.0 && 0.0 <= s.mean_ci95_blocking.hi) ? 1 : 0;
    std_hits += (s.std_ci95_blocking.lo <= 1.0 && 1.0 <= s.std_ci95_blocking.hi) ? 1 : 0;
  }
  const double c_mean = mean_hits / static_cast<double>(trials);
  const double c_std = std_hits / static_cast<double>(trials);
  std::printf("blocking coverage: mean %.3f, std %.3f\n", c_mean, c_std);
  EXPECT_GT(c_mean, 0.88);
  EXPECT_LT(c_mean, 0.98);
  EXPECT_GT(c_std, 0.88);
  EXPECT_LT(c_std, 0.98);
}

TEST(AnalysisStats, TapsNeededReachTheTargetAndNoFewerWould) {
  const double sigma = 0.003, tau = 2.0, target = 1e-4;
  const std::size_t n = taps_needed_for_mean(sigma, tau, target);
  EXPECT_LE(predicted_mean_half_width(sigma, tau, static_cast<double>(n)), target);
  EXPECT_GT(predicted_mean_half_width(sigma, tau, static_cast<double>(n - 1)), target);
  // Large-n limit: n ≈ 2τ (1.96 σ / target)² = 13830.
  EXPECT_NEAR(static_cast<double>(n), 2 * tau * std::pow(1.959964 * sigma / target, 2), 20.0);
  const std::size_t ns = taps_needed_for_std(0.5, 0.05);
  EXPECT_LE(predicted_relative_std_half_width(0.5, static_cast<double>(ns)), 0.05);
  EXPECT_GT(predicted_relative_std_half_width(0.5, static_cast<double>(ns - 1)), 0.05);
  // Large-n limit: relative half-width of σ ≈ 1.96/sqrt(2 n): n ≈ 768.
  EXPECT_NEAR(static_cast<double>(ns), std::pow(1.959964 / 0.05, 2) / 2.0, 10.0);
}

TEST(AnalysisStats, PrecisionCurveShrinksLikeOneOverRootN) {
  std::mt19937_64 rng(5);
  const auto x = gaussian_sample(3000, 0.818, 0.003, rng);
  const PrecisionCurve c = precision_curve(x);
  ASSERT_EQ(c.taps, (std::vector<std::size_t>{100, 200, 500, 1000, 2000, 3000}));
  // Half-width ∝ s/sqrt(n): from 100 to 3000 taps it shrinks by sqrt(30) ≈ 5.5, up to the
  // sampling error of s on 100 taps (7 %) and the t quantile (1.98 vs 1.96).
  EXPECT_NEAR(c.mean_half_width_textbook.front() / c.mean_half_width_textbook.back(),
              std::sqrt(30.0), 0.25 * std::sqrt(30.0));
  EXPECT_NEAR(c.std_half_width_textbook.front() / c.std_half_width_textbook.back(), std::sqrt(30.0),
              0.25 * std::sqrt(30.0));
}

}  // namespace
}  // namespace edwards::analysis
