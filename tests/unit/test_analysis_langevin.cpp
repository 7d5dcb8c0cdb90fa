#include <gtest/gtest.h>

#include <cmath>

#include "engine/analysis/langevin.h"
#include "engine/analysis/quadron_ensemble.h"

namespace edwards::analysis {
namespace {

TEST(AnalysisLangevin, SeriesAndClosedFormAgreeWhereBothAreAccurate) {
  // Closed forms evaluated in long double, away from the cancellation.
  for (const double x : {1e-3, 1.1e-2, 0.05, 0.5, 2.0, 10.0, -0.7}) {
    const long double lx = x;
    const long double l = 1.0L / std::tanh(lx) - 1.0L / lx;
    const long double s = std::sinh(lx);
    const long double dl = 1.0L / (lx * lx) - 1.0L / (s * s);
    EXPECT_NEAR(langevin(x), static_cast<double>(l), 1e-12) << x;
    EXPECT_NEAR(langevin_derivative(x), static_cast<double>(dl), 1e-10) << x;
    EXPECT_NEAR(log_sinhc(x), static_cast<double>(std::log(s / lx)), 1e-12) << x;
  }
  EXPECT_NEAR(langevin(1e-8), 1e-8 / 3.0, 1e-22);
  EXPECT_DOUBLE_EQ(langevin_derivative(0.0), 1.0 / 3.0);
  EXPECT_NEAR(langevin(1e3), 1.0 - 1e-3, 1e-15);
  EXPECT_NEAR(log_sinhc(800.0), 800.0 - std::log(2.0) - std::log(800.0), 1e-9);
}

TEST(AnalysisLangevin, InverseInvertsAcrossTheRange) {
  for (const double x : {-30.0, -1.0, -1e-5, 1e-6, 0.3, 3.0, 40.0}) {
    EXPECT_NEAR(inverse_langevin(langevin(x)), x, 1e-8 * std::max(1.0, std::abs(x))) << x;
  }
}

// The sampler against the closed forms of eqs. (meanvolumeideal) and (sigmaVvonv), on
// 20000 taps: the mean within 4 standard errors, the variance within 4 of its standard
// errors (sqrt(2/n) relative for a near-Gaussian W).
TEST(AnalysisQuadronEnsemble, SamplesHaveTheCanonicalMeanAndVariance) {
  const QuadronEnsemble e = QuadronEnsemble::from_packing_limits(73, 0.131, 0.81, 0.855);
  EXPECT_NEAR(static_cast<double>(e.cells) * e.v0 / e.grain_area, 1.0 / 0.81, 1e-12);
  EXPECT_NEAR(static_cast<double>(e.cells) * (e.v0 - e.delta) / e.grain_area, 1.0 / 0.855, 1e-12);
  for (const double beta : {-2000.0, 0.0, 5000.0, 50000.0}) {
    const auto phi = e.sample_phi(beta, 20000, 3);
    double sum = 0.0, sum2 = 0.0;
    for (const double p : phi) sum += e.grain_area / p;
    const double m = sum / 20000.0;
    for (const double p : phi) sum2 += std::pow(e.grain_area / p - m, 2);
    const double var = sum2 / 19999.0;
    const double want_var = e.volume_variance(beta);
    EXPECT_NEAR(m, e.mean_volume(beta), 4.0 * std::sqrt(want_var / 20000.0)) << beta;
    EXPECT_NEAR(var / want_var, 1.0, 4.0 * std::sqrt(2.0 / 20000.0)) << beta;
  }
  // ln Z difference equals the integral of -⟨W⟩ over β (eq. (meanVolume)), by Simpson.
  double integral = 0.0;
  const int k = 200;
  for (int i = 0; i <= k; ++i) {
    const double b = 4000.0 + 2000.0 * i / k;
    const double w = (i == 0 || i == k) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    integral += w * e.mean_volume(b);
  }
  integral *= 2000.0 / k / 3.0;
  EXPECT_NEAR(e.log_partition(6000.0) - e.log_partition(4000.0), -integral, 1e-9);
}

}  // namespace
}  // namespace edwards::analysis
