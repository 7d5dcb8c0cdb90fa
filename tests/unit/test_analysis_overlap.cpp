#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/analysis/logistic.h"
#include "engine/analysis/overlap_histogram.h"
#include "engine/analysis/quadron_ensemble.h"

namespace edwards::analysis {
namespace {

const QuadronEnsemble kEnsemble = QuadronEnsemble::from_packing_limits(73, 0.131, 0.81, 0.855);

std::vector<double> volumes(double beta, std::size_t n, std::uint64_t seed) {
  std::vector<double> v = kEnsemble.sample_phi(beta, n, seed);
  for (double& x : v) x = kEnsemble.grain_area / x;
  return v;
}

// Exact canonical samples (3000 taps each, reference β0 = 5000 m⁻², series β = 4000 and
// 6500 m⁻²): β - β0 = -slope and ln Z - ln Z0 = -intercept are known in closed form
// (eq. (iqZ); the (2Δ)^N of the density of states cancels in the difference). Tolerance:
// 3 bootstrap standard errors. The KDE estimate carries a smoothing bias of about
// -(h/σ)² = -1.06² n^(-2/5) = -4.6 % of the slope at n = 3000 (about one standard error,
// docs/analysis.md); the logistic estimate has none.
struct KnownAnswer {
  double beta;
  std::uint64_t seed;
};

class AnalysisOverlapKnownAnswer : public ::testing::TestWithParam<KnownAnswer> {};

TEST_P(AnalysisOverlapKnownAnswer, BothEstimatorsRecoverBetaAndLnZDifferences) {
  const double beta0 = 5000.0;
  const auto ref = volumes(beta0, 3000, 1);
  const auto series = volumes(GetParam().beta, 3000, GetParam().seed);
  const double beta_rel = GetParam().beta - beta0;
  const double ln_z_rel = kEnsemble.log_partition(GetParam().beta) - kEnsemble.log_partition(beta0);
  OverlapOptions options;
  options.bootstrap = 100;
  for (const auto& e :
       {kde_overlap(series, ref, options), logistic_overlap(series, ref, options)}) {
    ASSERT_TRUE(e.has_value());
    EXPECT_GT(e->bootstrap_replicates, 95u);
    EXPECT_NEAR(-e->slope, beta_rel, 3.0 * e->slope_stderr) << e->method;
    EXPECT_NEAR(-e->intercept, ln_z_rel, 3.0 * e->intercept_stderr) << e->method;
    // The standard error is that of a 3000-tap comparison (about 50 m⁻²), not a tiny
    // grid-point number: within a factor 2 of the large-sample value sqrt(2/n)/σ_W.
    const double sigma_w = std::sqrt(kEnsemble.volume_variance(beta0));
    EXPECT_NEAR(e->slope_stderr / (std::sqrt(2.0 / 3000.0) / sigma_w), 1.0, 0.5) << e->method;
    EXPECT_TRUE(e->warnings.empty()) << e->method << ": " << e->warnings.front();
  }
}

INSTANTIATE_TEST_SUITE_P(QuadronEnsemble, AnalysisOverlapKnownAnswer,
                         ::testing::Values(KnownAnswer{4000.0, 2}, KnownAnswer{6500.0, 3}));

TEST(AnalysisOverlap, FitRangeIsWhereBothDensitiesExceedFivePercent) {
  const auto ref = volumes(5000, 2000, 4);
  const auto series = volumes(4000, 2000, 5);
  const KernelDensity a(series, Kernel::kGaussian, silverman_bandwidth(series));
  const KernelDensity b(ref, Kernel::kGaussian, silverman_bandwidth(ref));
  const Range r = overlap_range(a, b);
  ASSERT_FALSE(r.empty());
  double max_a = 0.0, max_b = 0.0;
  for (double v = r.lo - 0.003; v < r.hi + 0.003; v += 1e-6) {
    max_a = std::max(max_a, a(v));
    max_b = std::max(max_b, b(v));
  }
  // At the ends one density is at 5 % of its maximum (to the interpolation's accuracy),
  // and the other above it.
  const double at_lo = std::min(a(r.lo) / max_a, b(r.lo) / max_b);
  const double at_hi = std::min(a(r.hi) / max_a, b(r.hi) / max_b);
  EXPECT_NEAR(at_lo, 0.05, 0.002);
  EXPECT_NEAR(at_hi, 0.05, 0.002);
  EXPECT_GT(std::min(a(0.5 * (r.lo + r.hi)) / max_a, b(0.5 * (r.lo + r.hi)) / max_b), 0.05);
}

// Appendix A: two Gaussians of different width give Q^g(V) with curvature
// -(1/σ1² - 1/σ0²)/2 ≠ 0; the tool must measure it and warn. Widths 1 and 1.3 (arbitrary
// units), 3000 taps each.
TEST(AnalysisOverlap, GaussiansOfDifferentWidthGiveCurvedQAndAWarning) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> g0(10.0, 1.0), g1(10.5, 1.3);
  std::vector<double> ref(3000), series(3000);
  for (double& v : ref) v = g0(rng);
  for (double& v : series) v = g1(rng);
  OverlapOptions options;
  options.bootstrap = 100;
  const auto e = kde_overlap(series, ref, options);
  ASSERT_TRUE(e.has_value());
  // The KDE widens both: σ² → σ² + h², so compare with the smoothed widths.
  const double h0 = silverman_bandwidth(ref), h1 = silverman_bandwidth(series);
  const double expected = -0.5 * (1.0 / (1.69 + h1 * h1) - 1.0 / (1.0 + h0 * h0));
  EXPECT_NEAR(*e->curvature, expected, 3.0 * *e->curvature_stderr);
  ASSERT_FALSE(e->warnings.empty());
  EXPECT_NE(e->warnings.front().find("q_curved"), std::string::npos);
}

// Gaussians of equal width: Q is a straight line, no warning.
TEST(AnalysisOverlap, GaussiansOfEqualWidthGiveStraightQ) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g0(10.0, 1.0), g1(10.5, 1.0);
  std::vector<double> ref(3000), series(3000);
  for (double& v : ref) v = g0(rng);
  for (double& v : series) v = g1(rng);
  OverlapOptions options;
  options.bootstrap = 100;
  const auto e = kde_overlap(series, ref, options);
  ASSERT_TRUE(e.has_value());
  EXPECT_TRUE(e->warnings.empty());
  EXPECT_LT(std::abs(*e->curvature), 3.0 * *e->curvature_stderr);
}

TEST(AnalysisOverlap, SamplesWithoutOverlapGiveNoEstimate) {
  std::vector<double> ref(500), series(500);
  std::mt19937_64 rng(10);
  std::normal_distribution<double> g(0.0, 1.0);
  for (double& v : ref) v = g(rng);
  for (double& v : series) v = 20.0 + g(rng);
  OverlapOptions options;
  options.bootstrap = 10;
  EXPECT_FALSE(kde_overlap(series, ref, options).has_value());
  EXPECT_FALSE(logistic_overlap(series, ref, options).has_value());
  EXPECT_FALSE(logistic_q_line(series, ref).has_value());
}

TEST(AnalysisOverlap, BootstrapIsReproducibleWithAFixedSeed) {
  const auto ref = volumes(5000, 500, 11);
  const auto series = volumes(4500, 500, 12);
  OverlapOptions options;
  options.bootstrap = 20;
  options.seed = 42;
  const auto a = kde_overlap(series, ref, options);
  const auto b = kde_overlap(series, ref, options);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->slope_stderr, b->slope_stderr);
  options.seed = 43;
  const auto c = kde_overlap(series, ref, options);
  EXPECT_NE(a->slope_stderr, c->slope_stderr);
}

}  // namespace
}  // namespace edwards::analysis
