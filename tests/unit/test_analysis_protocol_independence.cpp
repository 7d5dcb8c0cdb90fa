#include <gtest/gtest.h>

#include <cmath>
#include <map>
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
