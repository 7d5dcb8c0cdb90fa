#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "engine/analysis/normality.h"

namespace edwards::analysis {
namespace {

TEST(AnalysisNormality, BinRule) {
  EXPECT_EQ(normality_bin_count(3000), 50);  // ceil(2 · 3000^0.4) = ceil(49.2)
  EXPECT_EQ(normality_bin_count(100), 13);   // ceil(12.6)
  EXPECT_EQ(normality_bin_count(40), 8);     // capped at n/5
  EXPECT_EQ(normality_bin_count(20), 4);
}

TEST(AnalysisNormality, RejectsSkewedData) {
  std::mt19937_64 rng(3);
  std::exponential_distribution<double> dist(1.0);
  std::vector<double> x(3000);
  for (double& v : x) v = dist(rng);
  const NormalityTest t = chi_square_normality(x);
  EXPECT_EQ(t.dof, t.bins - 3);
  EXPECT_TRUE(t.rejected_at_5pct);
  EXPECT_LT(t.p_value, 1e-10);
}

// On 300 normal samples of 3000 the test rejects at its nominal 5 % rate (binomial s.e.
// 1.3 %; band [1 %, 10 %]), and the fixed first sample is not rejected.
TEST(AnalysisNormality, RejectsNormalDataAtTheNominalRate) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> dist(0.818, 0.003);
  int rejected = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<double> x(3000);
    for (double& v : x) v = dist(rng);
    const NormalityTest t = chi_square_normality(x);
    if (trial == 0) {
      EXPECT_FALSE(t.rejected_at_5pct) << "p = " << t.p_value;
    }
    rejected += t.rejected_at_5pct ? 1 : 0;
  }
  EXPECT_GT(rejected / 300.0, 0.01);
  EXPECT_LT(rejected / 300.0, 0.10);
}

}  // namespace
}  // namespace edwards::analysis
