#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/analysis/block_bootstrap.h"
#include "engine/analysis/ideal_quadron.h"
#include "engine/analysis/logistic.h"
#include "engine/analysis/quadron_ensemble.h"
#include "engine/analysis/stats.h"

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
    pts.push_back({br, 0.0, quadron_inverse_phi(br + beta0, a, kLimits), 0.0, {}, {}});
  }
  std::string error;
  const auto fit = fit_ideal_quadron(pts, kLimits, &error);
  ASSERT_TRUE(fit.has_value()) << error;
  EXPECT_NEAR(fit->nz_over_vg / a, 1.0, 1e-7);
  EXPECT_NEAR(fit->beta0 / beta0, 1.0, 1e-7);
  EXPECT_LT(fit->residual_rms, 1e-12);
}

// Two groups with independent errors (no replicates: diagonal weights) are two separate
// problems: the joint fit gives each group its own fit's parameters and errors, and no
// covariance between the groups.
TEST(AnalysisIdealQuadron, GroupsWithIndependentErrorsFitAsTheirSeparateFits) {
  std::vector<QuadronPoint> a, b, all;
  std::vector<std::size_t> group;
  int sign = 1;
  for (const double br : {-2000.0, -1000.0, 0.0, 1500.0, 4000.0}) {
    sign = -sign;
    a.push_back(
        {br, 50.0, quadron_inverse_phi(br + 5000.0, 556.5, kLimits) + sign * 5e-5, 5e-5, {}, {}});
    b.push_back({br + 300.0,
                 40.0,
                 quadron_inverse_phi(br + 5600.0, 480.0, kLimits) - sign * 4e-5,
                 4e-5,
                 {},
                 {}});
  }
  for (const auto& q : a) {
    all.push_back(q);
    group.push_back(0);
  }
  for (const auto& q : b) {
    all.push_back(q);
    group.push_back(1);
  }
  std::string error;
  const auto fa = fit_ideal_quadron(a, kLimits, &error);
  const auto fb = fit_ideal_quadron(b, kLimits, &error);
  ASSERT_TRUE(fa && fb) << error;
  const auto j = fit_ideal_quadron_groups(all, group, {fa->nz_over_vg, fb->nz_over_vg},
                                          {fa->beta0, fb->beta0}, kLimits, &error);
  ASSERT_TRUE(j) << error;
  EXPECT_EQ(j->dof, 10 - 4);
  EXPECT_NEAR(j->nz_over_vg[0] / fa->nz_over_vg, 1.0, 1e-9);
  EXPECT_NEAR(j->nz_over_vg[1] / fb->nz_over_vg, 1.0, 1e-9);
  EXPECT_NEAR(j->beta0[0] - fa->beta0, 0.0, 1e-6);
  EXPECT_NEAR(j->beta0[1] - fb->beta0, 0.0, 1e-6);
  EXPECT_NEAR(j->chi2, fa->chi2 + fb->chi2, 1e-9 * (fa->chi2 + fb->chi2));
  // Errors: each separate fit scales its covariance by its own χ²/dof (when above 1), the joint
  // fit by the pooled one; compare unscaled.
  const auto unscaled = [](double chi2, int dof) { return std::max(1.0, chi2 / dof); };
  const double sa = unscaled(fa->chi2, fa->dof), sb = unscaled(fb->chi2, fb->dof);
  const double sj = unscaled(j->chi2, j->dof);
  EXPECT_NEAR(j->covariance[0] / sj, fa->nz_over_vg_stderr * fa->nz_over_vg_stderr / sa,
              1e-6 * j->covariance[0] / sj);
  EXPECT_NEAR(j->covariance[2 * 4 + 2] / sj, fb->nz_over_vg_stderr * fb->nz_over_vg_stderr / sb,
              1e-6 * j->covariance[2 * 4 + 2] / sj);
  for (const int r : {0, 1}) {
    for (const int c : {2, 3}) {
      EXPECT_NEAR(j->covariance[r * 4 + c], 0.0,
                  1e-9 * std::sqrt(j->covariance[r * 4 + r] * j->covariance[c * 4 + c]));
    }
  }
  // A group of one point is refused, naming the rule.
  EXPECT_FALSE(fit_ideal_quadron_groups(all, std::vector<std::size_t>(10, 0), {556.5, 480.0},
                                        {5000.0, 5600.0}, kLimits, &error));
  EXPECT_NE(error.find("two series per group"), std::string::npos) << error;
}

TEST(AnalysisIdealQuadron, RejectsTooFewOrInconsistentPoints) {
  std::string error;
  EXPECT_FALSE(fit_ideal_quadron({{0.0, 0.0, 1.22, 1e-4, {}, {}}}, kLimits, &error).has_value());
  EXPECT_NE(error.find("two"), std::string::npos);
  // 1/φ̄ growing with β: denser packings at lower β, impossible in the model.
  EXPECT_FALSE(
      fit_ideal_quadron({{0.0, 0.0, 1.220, 1e-5, {}, {}}, {1000.0, 10.0, 1.225, 1e-5, {}, {}}},
                        kLimits, &error)
          .has_value());
}

// The fit's parameter errors against their spread over 30 independent known-answer ladders
// (β = 3500, 5000 (reference), 6500, 8000 m⁻², 1000 exact taps each, pairwise logistic
// β_rel, 40 shared bootstrap replicates). With the bootstrap covariance of the residuals
// the mean reported error must match the observed spread: the spread of 30 values has a
// relative error of 1/sqrt(58) ≈ 13 %, so the band is [0.7, 1.45]. The fit with
// independent effective variances is printed for comparison (docs/analysis.md).
TEST(AnalysisIdealQuadron, CorrelatedFitErrorsMatchTheirSpreadOverRepeatedSamples) {
  const QuadronEnsemble e = QuadronEnsemble::from_packing_limits(73, 0.131, 0.81, 0.855);
  const std::vector<double> betas{3500.0, 5000.0, 6500.0, 8000.0};
  const std::size_t ref = 1, taps = 1000, replicates = 40;
  const int trials = 30;
  std::vector<double> a_c, b_c, sa_c, sb_c, a_i, b_i, sa_i, sb_i;
  for (int t = 0; t < trials; ++t) {
    std::vector<std::vector<double>> v(betas.size());
    std::vector<Replicates> reps(betas.size());
    for (std::size_t k = 0; k < betas.size(); ++k) {
      v[k] = e.sample_phi(betas[k], taps, 1000 * static_cast<std::uint64_t>(t) + k);
      for (double& x : v[k]) x = e.grain_area / x;
      reps[k] = draw_replicates(v[k], bootstrap_block_length(taps, 0.5), replicates,
                                seed_for(static_cast<std::uint64_t>(t), std::to_string(k)));
    }
    std::vector<QuadronPoint> correlated, independent;
    for (std::size_t k = 0; k < betas.size(); ++k) {
      QuadronPoint q;
      std::vector<double> phi(v[k].size());
      for (std::size_t i = 0; i < phi.size(); ++i) phi[i] = e.grain_area / v[k][i];
      const double m = mean(phi);
      q.inverse_phi = 1.0 / m;
      q.inverse_phi_stderr =
          standard_deviation(phi) / std::sqrt(static_cast<double>(taps)) / (m * m);
      std::optional<OverlapEstimate> est;
      if (k != ref) {
        est = logistic_overlap(v[k], v[ref], OverlapOptions{}, reps[k], reps[ref]);
        ASSERT_TRUE(est);
        q.beta_rel = -est->slope;
        q.beta_rel_stderr = est->slope_stderr;
      }
      independent.push_back(q);
      for (std::size_t b = 0; b < replicates; ++b) {
        double sum = 0.0;
        for (const double x : reps[k][b]) sum += e.grain_area / x;
        q.inverse_phi_replicates.push_back(static_cast<double>(taps) / sum);
        q.beta_rel_replicates.push_back(est ? -est->slope_replicates[b] : 0.0);
      }
      correlated.push_back(q);
    }
    std::string error;
    const auto c = fit_ideal_quadron(correlated, kLimits, &error);
    const auto i = fit_ideal_quadron(independent, kLimits, &error);
    ASSERT_TRUE(c && i) << error;
    EXPECT_TRUE(c->correlated);
    EXPECT_FALSE(i->correlated);
    a_c.push_back(c->nz_over_vg);
    b_c.push_back(c->beta0);
    sa_c.push_back(c->nz_over_vg_stderr);
    sb_c.push_back(c->beta0_stderr);
    a_i.push_back(i->nz_over_vg);
    b_i.push_back(i->beta0);
    sa_i.push_back(i->nz_over_vg_stderr);
    sb_i.push_back(i->beta0_stderr);
  }
  const double ratio_a = mean(sa_c) / standard_deviation(a_c);
  const double ratio_b = mean(sb_c) / standard_deviation(b_c);
  std::printf(
      "quadron fit, error/spread: bootstrap covariance nz %.2f beta0 %.2f (spread %.1f, "
      "%.0f; mean %.1f, %.0f) | independent nz %.2f beta0 %.2f (spread %.1f, %.0f)\n",
      ratio_a, ratio_b, standard_deviation(a_c), standard_deviation(b_c), mean(a_c), mean(b_c),
      mean(sa_i) / standard_deviation(a_i), mean(sb_i) / standard_deviation(b_i),
      standard_deviation(a_i), standard_deviation(b_i));
  EXPECT_GT(ratio_a, 0.7);
  EXPECT_LT(ratio_a, 1.45);
  EXPECT_GT(ratio_b, 0.7);
  EXPECT_LT(ratio_b, 1.45);
  // And the estimates are unbiased within their spread/sqrt(30) (×3).
  EXPECT_NEAR(mean(a_c), 73 / 0.131, 3.0 * standard_deviation(a_c) / std::sqrt(30.0));
  EXPECT_NEAR(mean(b_c), 5000.0, 3.0 * standard_deviation(b_c) / std::sqrt(30.0));
}

}  // namespace
}  // namespace edwards::analysis
