#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/analysis/block_bootstrap.h"
#include "random_series.h"

namespace edwards::analysis {
namespace {

double mean_of(const std::vector<double>& x) {
  double s = 0.0;
  for (const double v : x) s += v;
  return s / static_cast<double>(x.size());
}

// The moving-block bootstrap's variance of the mean of AR(1) series against the exact
// Var(x̄) = (1/n) [1 + 2 Σ_k (1 − k/n) ρ^k]: on average over 200 series of 3000 taps, as low
// as block_bootstrap_variance_bias predicts (0 for independent taps, −9 % at τ_int 1.5,
// −19 % at 3, with the block length of the rule). Tolerance 0.03: the mean over 200 series of
// a ratio whose spread is √(4L/3n) ≈ 0.08 has a standard error of 0.006, and the series'
// finite length adds about −L/n = −0.5 % that the long-series formula leaves out.
TEST(AnalysisBlockBootstrap, VarianceOfTheMeanIsAsLowAsTheBartlettWindowPredicts) {
  const std::size_t n = 3000;
  for (const double tau : {0.5, 1.5, 3.0}) {
    const double rho = (2.0 * tau - 1.0) / (2.0 * tau + 1.0);
    double sum = 1.0, rk = 1.0;
    for (std::size_t k = 1; k < n; ++k) {
      rk *= rho;
      sum += 2.0 * (1.0 - static_cast<double>(k) / static_cast<double>(n)) * rk;
    }
    const double exact = sum / static_cast<double>(n);
    const std::size_t block = bootstrap_block_length(n, tau);
    std::mt19937_64 rng(4242 + static_cast<std::uint64_t>(10 * tau));
    double ratio = 0.0;
    const int series = 200;
    for (int s = 0; s < series; ++s) {
      const auto x = test_support::ar1_sample(n, rho, rng);
      std::vector<double> means;
      for (const auto& r : draw_replicates(x, block, 200, 1000 + s)) means.push_back(mean_of(r));
      ratio += std::pow(replicate_std(means), 2) / exact;
    }
    EXPECT_NEAR(ratio / series, 1.0 + block_bootstrap_variance_bias(block, tau), 0.03)
        << "tau_int " << tau << ", blocks of " << block;
  }
  EXPECT_EQ(block_bootstrap_variance_bias(15, 0.5), 0.0);
  EXPECT_NEAR(block_bootstrap_variance_bias(10, 1.5), -8.0 / 60.0, 1e-15);
}

}  // namespace
}  // namespace edwards::analysis
