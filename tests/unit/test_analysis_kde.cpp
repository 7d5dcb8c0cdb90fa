#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "engine/analysis/kde.h"
#include "engine/analysis/stats.h"

namespace edwards::analysis {
namespace {

std::vector<double> sample(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::gamma_distribution<double> dist(4.0, 0.001);  // skewed, so that nothing is symmetric
  std::vector<double> x(n);
  for (double& v : x) v = 0.8 + dist(rng);
  return x;
}

// The kernels written out independently of kde.cpp.
double brute_force(const std::vector<double>& x, double at, double h, Kernel k) {
  double sum = 0.0;
  for (const double xi : x) {
    const double u = (at - xi) / h;
    switch (k) {
      case Kernel::kGaussian:
        sum += std::exp(-u * u / 2.0) / std::sqrt(2.0 * std::numbers::pi);
        break;
      case Kernel::kEpanechnikov:
        sum += u * u <= 1.0 ? 0.75 * (1.0 - u * u) : 0.0;
        break;
      case Kernel::kBox:
        sum += (u >= -0.5 && u <= 0.5) ? 1.0 : 0.0;
        break;
    }
  }
  return sum / (static_cast<double>(x.size()) * h);
}

TEST(AnalysisKde, SilvermanBandwidthIsThePapersRule) {
  const auto x = sample(3000, 1);
  EXPECT_DOUBLE_EQ(silverman_bandwidth(x), 1.06 * standard_deviation(x) * std::pow(3000.0, -0.2));
}

TEST(AnalysisKde, ParsesKernelNames) {
  EXPECT_EQ(parse_kernel("gaussian"), Kernel::kGaussian);
  EXPECT_EQ(parse_kernel("epanechnikov"), Kernel::kEpanechnikov);
  EXPECT_EQ(parse_kernel("box"), Kernel::kBox);
  EXPECT_FALSE(parse_kernel("cauchy").has_value());
}

class AnalysisKdeKernels : public ::testing::TestWithParam<Kernel> {};

// The estimate equals the brute-force sum over all points (the Gaussian is cut at 8 h,
// which changes it by less than 1e-13 relative to the peak).
TEST_P(AnalysisKdeKernels, EqualsBruteForceSum) {
  const auto x = sample(500, 2);
  const double h = silverman_bandwidth(x);
  const KernelDensity kde(x, GetParam(), h);
  for (double at = 0.798; at < 0.825; at += 0.00037) {
    const double expected = brute_force(x, at, h, GetParam());
    EXPECT_NEAR(kde(at), expected, 1e-12 * (1.0 + expected)) << "at " << at;
  }
}

// ∫ P = 1 and ∫ (x - x̄)² P = s²(n-1)/n + (kernel_std h)² (the kernel adds its variance),
// by the midpoint rule on h/2000 steps. Box: each of its 2n jumps costs at most one step of
// 1/(n h), so 2 · (1/2000) = 1e-3 in the integral; the others are smooth enough for 1e-7.
TEST_P(AnalysisKdeKernels, IntegratesToOneAndAddsTheKernelVariance) {
  const auto x = sample(400, 3);
  const double h = silverman_bandwidth(x);
  const KernelDensity kde(x, GetParam(), h);
  const double lo = kde.min() - 9.0 * h, hi = kde.max() + 9.0 * h, step = h / 2000.0;
  const double m = mean(x);
  double integral = 0.0, second = 0.0;
  for (double at = lo + 0.5 * step; at < hi; at += step) {
    const double p = kde(at);
    integral += p * step;
    second += (at - m) * (at - m) * p * step;
  }
  const bool box = GetParam() == Kernel::kBox;
  EXPECT_NEAR(integral, 1.0, box ? 1e-3 : 1e-7);
  const double s = standard_deviation(x);
  const double expected = s * s * 399.0 / 400.0 + std::pow(kernel_std(GetParam()) * h, 2);
  EXPECT_NEAR(second / expected, 1.0, box ? 2e-3 : 1e-6);
}

INSTANTIATE_TEST_SUITE_P(AllKernels, AnalysisKdeKernels,
                         ::testing::Values(Kernel::kGaussian, Kernel::kEpanechnikov, Kernel::kBox));

}  // namespace
}  // namespace edwards::analysis
