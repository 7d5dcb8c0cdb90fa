#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "engine/analysis/stats.h"
#include "engine/analysis/transient.h"
#include "random_series.h"

namespace edwards::analysis {
namespace {

using test_support::ar1_sample;

// MSER written out as defined, O(m²), for comparison with the suffix sums.
std::size_t mser_direct(const std::vector<double>& x, std::size_t batch) {
  const std::size_t m = x.size() / batch;
  std::vector<double> z(m, 0.0);
  for (std::size_t j = 0; j < m; ++j) {
    for (std::size_t k = 0; k < batch; ++k) z[j] += x[j * batch + k] / static_cast<double>(batch);
  }
  double best = 1e300;
  std::size_t best_d = 0;
  for (std::size_t d = 0; d <= m / 2; ++d) {
    double mean_d = 0.0;
    for (std::size_t j = d; j < m; ++j) mean_d += z[j];
    mean_d /= static_cast<double>(m - d);
    double ss = 0.0;
    for (std::size_t j = d; j < m; ++j) ss += (z[j] - mean_d) * (z[j] - mean_d);
    const double v = ss / (static_cast<double>(m - d) * static_cast<double>(m - d));
    if (v < best * (1.0 - 1e-12)) {
      best = v;
      best_d = d;
    }
  }
  return best_d * batch;
}

TEST(MserTransient, AgreesWithTheDefinitionWrittenOut) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 300; ++trial) {
    const std::size_t n = 20 + trial * 7 % 400;
    std::vector<double> x = ar1_sample(n, 0.3, rng);
    // φ-like values with a transient of random size, so that d* varies.
    const double amplitude = 0.01 * (trial % 5);
    for (std::size_t t = 0; t < n; ++t)
      x[t] = 0.82 + 0.003 * x[t] - amplitude * std::exp(-0.1 * static_cast<double>(t));
    EXPECT_EQ(mser_transient(x).discard, mser_direct(x, kMserBatch)) << "trial " << trial;
  }
}

TEST(MserTransient, ShortSeriesDiscardNothingAndSayUnsettled) {
  const std::vector<double> x(19, 0.8);
  const TransientEstimate e = mser_transient(x);
  EXPECT_EQ(e.discard, 0U);
  EXPECT_EQ(e.batches, 3U);
  EXPECT_FALSE(e.settled);
  EXPECT_THROW(mser_transient(x, 0), std::invalid_argument);
}

// Print the distributions the two tests below bound (run with --gtest_filter=MserTransient.*).
TEST(MserTransient, RemovesTheBiasOfATransientAndKeepsSteadySeriesWhole) {
  constexpr int kSeeds = 200;
  constexpr std::size_t kTaps = 1000;
  // A transient of 30 σ decaying over 10 taps: its bias on the whole mean is about 30 · 10.5 /
  // 1000 = 0.32 σ, 7.3 standard errors of the mean (τ_int = 0.93 at ρ = 0.3).
  const double se = std::sqrt(2.0 * (1.3 / 1.4) / static_cast<double>(kTaps));
  std::mt19937_64 rng(11);
  int unbiased = 0;
  int raw_unbiased = 0;
  std::vector<std::size_t> steady_discards;
  std::vector<std::size_t> transient_discards;
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::vector<double> steady = ar1_sample(kTaps, 0.3, rng);
    steady_discards.push_back(mser_transient(steady).discard);
    std::vector<double> x = ar1_sample(kTaps, 0.3, rng);
    for (std::size_t t = 0; t < kTaps; ++t) x[t] += 30.0 * std::exp(-static_cast<double>(t) / 10.0);
    const TransientEstimate e = mser_transient(x);
    transient_discards.push_back(e.discard);
    const std::span<const double> kept(x.data() + e.discard, x.size() - e.discard);
    if (std::abs(mean(kept)) < 2.0 * se) ++unbiased;
    if (std::abs(mean(x)) < 2.0 * se) ++raw_unbiased;
  }
  std::sort(steady_discards.begin(), steady_discards.end());
  std::sort(transient_discards.begin(), transient_discards.end());
  std::printf(
      "MSER-5 on %d seeds of %zu taps: steady discards median %zu, 90 %% %zu, max %zu; "
      "transient discards min %zu, median %zu, max %zu; means within 2 SE: %d kept, %d "
      "whole\n",
      kSeeds, kTaps, steady_discards[kSeeds / 2], steady_discards[kSeeds * 9 / 10],
      steady_discards.back(), transient_discards.front(), transient_discards[kSeeds / 2],
      transient_discards.back(), unbiased, raw_unbiased);
  // The whole series is biased in every seed; what MSER keeps is unbiased as often as an
  // unbiased mean would be (95 %), less a margin for the binomial scatter of 200 seeds (±3 %)
  // and the transient's leftover.
  EXPECT_EQ(raw_unbiased, 0);
  EXPECT_GE(unbiased, kSeeds * 88 / 100);
  // Where the transient is still above 2 σ (t < 10 ln 15 = 27) MSER never stops; a steady series
  // loses little: the median drop is below 2 % of the taps, 90 % of them below 10 %.
  EXPECT_GE(transient_discards.front(), 25U);
  EXPECT_LE(steady_discards[kSeeds / 2], kTaps / 50);
  EXPECT_LE(steady_discards[kSeeds * 9 / 10], kTaps / 10);
}

}  // namespace
}  // namespace edwards::analysis
