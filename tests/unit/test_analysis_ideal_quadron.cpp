#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/analysis/ideal_quadron.h"
#include "engine/analysis/quadron_ensemble.h"

namespace edwards::analysis {
namespace {

const PackingLimits kLimits{0.81, 0.855};

// The model in the paper's own form, eq. (phiidealquadr), term by term.
double paper_inverse_phi(double beta, double nz_over_vg) {
  const double inv_dphi = 1.0 / 0.81 - 1.0 / 0.855;
  return 1.0 / 0.81 + nz_over_vg / beta - inv_dphi / std::tanh(beta * inv_dphi / nz_over_vg);
}

TEST(AnalysisIdealQuadron, ModelIsThePapersFormulaAndTheEnsemblesMeanVolume) {
  const QuadronEnsemble e = QuadronEnsemble::from_packing_limits(73, 0.131, 0.81, 0.855);
  const double a = 73 / 0.131;
  for (const double beta : {500.0, 3000.0, 5000.0, 20000.0}) {
    EXPECT_NEAR(quadron_inverse_phi(beta, a, kLimits), paper_inverse_phi(beta, a), 1e-12);
    EXPECT_NEAR(quadron_inverse_phi(beta, a, kLimits), e.mean_volume(beta) / e.grain_area, 1e-12);
    EXPECT_NEAR(quadron_ln_z_rel(beta - 5000.0, 5000.0, a, 0.131, kLimits),
                e.log_partition(beta) - e.log_partition(5000.0), 1e-9);
    // σ_φ² = φ̄⁴ σ_W²/V_g² (to first order in the fluctuations).
    const double phi = 0.131 / e.mean_volume(beta);
    EXPECT_NEAR(quadron_phi_std(beta, a, 0.131, kLimits),
                phi * phi / 0.131 * std::sqrt(e.volume_variance(beta)), 1e-12);
  }
}

TEST(AnalysisIdealQuadron, FitRecoversParametersFromExactPoints) {
  const double a = 556.51, beta0 = 5000.0;
  std::vector<QuadronPoint> pts;
  for (const double br : {-2000.0, -1000.0, 0.0, 1500.0, 4000.0}) {
    pts.push_back({br, 0.0, quadron_inverse_phi(br + beta0, a, kLimits), 0.0});
  }
  std::string error;
  const auto fit = fit_ideal_quadron(pts, kLimits, &error);
  ASSERT_TRUE(fit.has_value()) << error;
  EXPECT_NEAR(fit->nz_over_vg / a, 1.0, 1e-7);
  EXPECT_NEAR(fit->beta0 / beta0, 1.0, 1e-7);
  EXPECT_LT(fit->residual_rms, 1e-12);
}

TEST(AnalysisIdealQuadron, RejectsTooFewOrInconsistentPoints) {
  std::string error;
  EXPECT_FALSE(fit_ideal_quadron({{0.0, 0.0, 1.22, 1e-4}}, kLimits, &error).has_value());
  EXPECT_NE(error.find("two"), std::string::npos);
  // 1/φ̄ growing with β: denser packings at lower β, impossible in the model.
  EXPECT_FALSE(
      fit_ideal_quadron({{0.0, 0.0, 1.220, 1e-5}, {1000.0, 10.0, 1.225, 1e-5}}, kLimits, &error)
          .has_value());
}

}  // namespace
}  // namespace edwards::analysis
