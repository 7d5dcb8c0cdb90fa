#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <vector>

#include "engine/analysis/ideal_quadron.h"
#include "engine/analysis/protocol_independence.h"

namespace edwards::analysis {
namespace {

const PackingLimits kLimits{0.81, 0.855};

// Points on the model curve with N z̄/V_g = a and β0 = 5000, each with stated errors
// and a deterministic offset of ±1 error in 1/φ̄ (so the fit has a non-zero χ²).
std::vector<QuadronPoint> curve_points(double a, std::vector<double> beta_rel, int sign) {
  std::vector<QuadronPoint> pts;
  for (const double br : beta_rel) {
    const double se = 6e-5;
    sign = -sign;
    pts.push_back({br, 40.0, quadron_inverse_phi(br + 5000.0, a, kLimits) + sign * se, se, {}, {}});
  }
  return pts;
}

TEST(AnalysisProtocolIndependence, BetaCurveInvertsTheModel) {
  QuadronFit fit;
  fit.nz_over_vg = 556.5;
  fit.beta0 = 5000.0;
  for (const double br : {-1000.0, 0.0, 3000.0}) {
    const double phi = 1.0 / quadron_inverse_phi(br + 5000.0, 556.5, kLimits);
    EXPECT_NEAR(quadron_beta_rel_curve(phi, fit, kLimits).beta_rel, br, 1e-6);
  }
}

TEST(AnalysisProtocolIndependence, SameCurveIsCloseDifferentCurveIsFar) {
  std::map<std::string, std::vector<QuadronPoint>> same{
      {"negative_g", curve_points(556.5, {-1500, -500, 0, 1000, 2500}, 1)},
      {"rotating_g", curve_points(556.5, {-1200, -300, 700, 1800, 3000}, -1)}};
  const ProtocolIndependence s = protocol_independence(same, kLimits);
  ASSERT_EQ(s.comparisons.size(), 1u);
  const ProtocolComparison& cs = s.comparisons[0];
  EXPECT_LT(std::abs(cs.z_nz_over_vg), 2.0);
  ASSERT_TRUE(cs.curves_overlap);
  EXPECT_LT(cs.curve_max_z, 2.0);
  EXPECT_GT(cs.p_value, 0.05);

  std::map<std::string, std::vector<QuadronPoint>> different{
      {"negative_g", curve_points(556.5, {-1500, -500, 0, 1000, 2500}, 1)},
      {"rotating_g", curve_points(430.0, {-1200, -300, 700, 1800, 3000}, -1)}};
  const ProtocolIndependence d = protocol_independence(different, kLimits);
  ASSERT_EQ(d.comparisons.size(), 1u);
  const ProtocolComparison& cd = d.comparisons[0];
  EXPECT_GT(std::abs(cd.z_nz_over_vg), 5.0);
  EXPECT_GT(cd.curve_max_z, 5.0);
  EXPECT_LT(cd.p_value, 1e-4);
}

// Standard normal deviates by Box–Muller from a fixed generator (the same on every library).
struct Normal {
  std::mt19937_64 engine;
  double operator()() {
    const double u1 = (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
};

// Both protocols on one curve (N z̄/V_g = 556.5, β0 = 5000), or the second on another, with
// the errors of a relative analysis: every β_rel but the reference's carries the same
// offset (the reference's own sampling error, sd `shared`), plus its own (sd 60), and 1/φ̄
// its own (sd 2e-5). Replicates are drawn the same way around the observed values, as the
// bootstrap does around the sample.
std::map<std::string, std::vector<QuadronPoint>> shared_reference_data(Normal& n, double a_b,
                                                                       double shared) {
  const std::vector<double> beta_a = {-1500, -500, 0, 1000, 2500};  // 0: the reference
  const std::vector<double> beta_b = {-1200, -300, 700, 1800, 3000};
  constexpr int kReplicates = 200;
  const double own = 60.0, phi_err = 2e-5;
  std::vector<double> offsets(kReplicates);
  for (double& o : offsets) o = shared * n();
  const double observed_offset = shared * n();
  std::map<std::string, std::vector<QuadronPoint>> out;
  auto make = [&](const std::vector<double>& betas, double a, bool has_reference) {
    std::vector<QuadronPoint> pts;
    for (const double br : betas) {
      const bool reference = has_reference && br == 0.0;
      QuadronPoint q;
      q.beta_rel = reference ? 0.0 : br + observed_offset + own * n();
      q.beta_rel_stderr = reference ? 0.0 : std::hypot(shared, own);
      q.inverse_phi = quadron_inverse_phi(br + 5000.0, a, kLimits) + phi_err * n();
      q.inverse_phi_stderr = phi_err;
      for (int b = 0; b < kReplicates; ++b) {
        q.beta_rel_replicates.push_back(reference ? 0.0 : q.beta_rel + offsets[b] + own * n());
        q.inverse_phi_replicates.push_back(q.inverse_phi + phi_err * n());
      }
      pts.push_back(q);
    }
    return pts;
  };
  out["negative_g"] = make(beta_a, 556.5, true);
  out["rotating_g"] = make(beta_b, a_b, false);
  return out;
}

// The p-value of one curve for both protocols is a test at its stated level when all β_rel
// share the reference's error, and the joint fit, which sees that the shared offset moves
// both protocols' parameters together, detects a 4 % change of N z̄/V_g that separate fits
// (each counting the offset, sd 400, in its own β0) mostly miss. 300 data sets: the
// rejection rate of a calibrated 5 % test lies in [2 %, 9 %] with probability 0.998
// (binomial). Measured with this seed: null 18 joint, 15 separate; alternative 298 and 58.
TEST(AnalysisProtocolIndependence, PValueIsCalibratedWhenTheReferenceIsShared) {
  Normal n{std::mt19937_64(20261218)};
  int joint_null = 0, separate_null = 0, joint_alt = 0, separate_alt = 0;
  constexpr int kSets = 300;
  for (int k = 0; k < kSets; ++k) {
    for (const double a_b : {556.5, 535.0}) {
      const auto data = shared_reference_data(n, a_b, 400.0);
      const ProtocolIndependence p = protocol_independence(data, kLimits);
      ASSERT_EQ(p.comparisons.size(), 1u);
      const ProtocolComparison& c = p.comparisons[0];
      ASSERT_TRUE(c.joint) << p.joint_error.value_or("");
      const auto& fa = *p.protocols[0].fit;
      const auto& fb = *p.protocols[1].fit;
      const ProtocolComparison s =
          compare_protocols("a", fa, 0, 0, "b", fb, 0, 0, kLimits);  // as if independent
      const bool null = a_b == 556.5;
      (null ? joint_null : joint_alt) += c.p_value < 0.05;
      (null ? separate_null : separate_alt) += s.p_value < 0.05;
    }
  }
  EXPECT_GE(joint_null, 6);
  EXPECT_LE(joint_null, 27);
  EXPECT_GE(joint_alt, 270);  // power ≥ 90 %
  EXPECT_GT(joint_alt, 2 * separate_alt);
  RecordProperty("joint_null", joint_null);
  RecordProperty("separate_null", separate_null);
  RecordProperty("joint_alt", joint_alt);
  RecordProperty("separate_alt", separate_alt);
  std::printf(
      "rejections at 5 %% of %d: null joint %d separate %d; alternative joint %d separate %d\n",
      kSets, joint_null, separate_null, joint_alt, separate_alt);
}

TEST(AnalysisProtocolIndependence, ProtocolWithOnePointHasAnErrorNotAFit) {
  std::map<std::string, std::vector<QuadronPoint>> in{
      {"a", curve_points(556.5, {-1500, 0, 2500}, 1)}, {"b", curve_points(556.5, {100}, 1)}};
  const ProtocolIndependence p = protocol_independence(in, kLimits);
  ASSERT_EQ(p.protocols.size(), 2u);
  EXPECT_TRUE(p.protocols[0].fit);
  EXPECT_FALSE(p.protocols[1].fit);
  EXPECT_TRUE(p.protocols[1].error);
  EXPECT_TRUE(p.comparisons.empty());
}

}  // namespace
}  // namespace edwards::analysis
