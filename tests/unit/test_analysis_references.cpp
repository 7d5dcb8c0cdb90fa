// The joint (multinomial) logistic estimator and the check with several references, on
// exact ideal-quadron samples (known β and ln Z) and on a deliberately non-canonical series.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "engine/analysis/analysis_json.h"
#include "engine/analysis/analyze.h"
#include "engine/analysis/logistic.h"
#include "engine/analysis/multinomial_logistic.h"
#include "engine/analysis/quadron_ensemble.h"
#include "engine/analysis/reference_consistency.h"

namespace edwards::analysis {
namespace {

const QuadronEnsemble kEnsemble = QuadronEnsemble::from_packing_limits(73, 0.131, 0.81, 0.855);

std::vector<double> volumes(double beta, std::size_t n, std::uint64_t seed) {
  std::vector<double> v = kEnsemble.sample_phi(beta, n, seed);
  for (double& x : v) x = kEnsemble.grain_area / x;
  return v;
}

// "b" + the β (built without operator+, which trips GCC 12's -Wrestrict).
std::string label(int beta) {
  std::string s = std::to_string(beta);
  s.insert(s.begin(), 'b');
  return s;
}

SeriesInput series(const std::string& name, std::vector<double> phi) {
  SeriesInput in;
  in.name = name;
  in.source = name + ".csv";
  in.phi = std::move(phi);
  return in;
}

// The β (m⁻²) of volume_ladder's samples.
const std::vector<double> kLadderBetas{3500, 5000, 6500, 8000};

// Volume samples at kLadderBetas, n taps each, seeds seed, seed + 1, ….
std::vector<std::vector<double>> volume_ladder(std::size_t n, std::uint64_t seed) {
  std::vector<std::vector<double>> v;
  for (const double beta : kLadderBetas) v.push_back(volumes(beta, n, seed++));
  return v;
}

std::vector<SeriesInput> ladder() {
  std::vector<SeriesInput> in;
  std::uint64_t seed = 71;
  for (const int beta : {3500, 5000, 6500, 8000}) {
    in.push_back(series(label(beta), kEnsemble.sample_phi(beta, 1500, seed++)));
  }
  return in;
}

AnalyzeOptions options_for(Method method) {
  AnalyzeOptions o;
  o.reference = "b5000";
  o.references = {"b6500"};
  o.grain_area = 0.131;
  o.method = method;
  o.bootstrap = 40;
  return o;
}

const nlohmann::json& find(const nlohmann::json& j, const std::string& name) {
  for (const auto& s : j["series"]) {
    if (s["name"] == name) return s;
  }
  throw std::runtime_error("no series " + name);
}

// With two series the softmax is the binary logistic regression: the same numbers.
TEST(AnalysisMultinomial, TwoSeriesIsThePairwiseLogisticRegression) {
  const auto ref = volumes(5000, 1500, 1), s = volumes(6500, 1500, 2);
  const auto joint = multinomial_q_lines({s, ref}, 1);
  const auto pair = logistic_q_line(s, ref);
  ASSERT_TRUE(joint && pair);
  EXPECT_NEAR(joint->slope[0], pair->slope, 1e-8 * std::abs(pair->slope));
  EXPECT_NEAR(joint->intercept[0], pair->intercept, 1e-8 * std::abs(pair->intercept));
  EXPECT_NEAR(slope_stderr(*joint, 0), pair->slope_stderr, 1e-6 * pair->slope_stderr);
  EXPECT_EQ(joint->slope[1], 0.0);
}

// Four series at once: β_rel and ln_z_rel within 3 Fisher standard errors of the exact
// values (independent taps, so Fisher is right here); choosing another reference shifts
// every slope by one constant, exactly (the softmax is invariant under it).
TEST(AnalysisMultinomial, RecoversKnownAnswersAndIsInvariantUnderTheReference) {
  const std::vector<double>& betas = kLadderBetas;
  const auto v = volume_ladder(2000, 20);
  const std::vector<std::span<const double>> samples(v.begin(), v.end());
  const auto fit = multinomial_q_lines(samples, 1);
  const auto other = multinomial_q_lines(samples, 2);
  ASSERT_TRUE(fit && other);
  for (std::size_t k = 0; k < betas.size(); ++k) {
    if (k == 1) continue;
    const double ln_z = kEnsemble.log_partition(betas[k]) - kEnsemble.log_partition(5000);
    EXPECT_NEAR(-fit->slope[k], betas[k] - 5000, 3.0 * slope_stderr(*fit, k)) << k;
    EXPECT_NEAR(-fit->intercept[k], ln_z, 3.0 * fit->intercept_stderr[k]) << k;
    EXPECT_NEAR(fit->slope[k] - other->slope[k], fit->slope[2], 1e-6 * std::abs(fit->slope[2]));
  }
}

// The slopes' full covariance: symmetric, the reference's row is 0, and it
// transforms as the slopes do under a change of reference (slope'_k = slope_k - slope_r', so
// var'_k = C_kk + C_r'r' - 2 C_kr' exactly: the inverse Fisher information is reparametrised
// linearly), which the fit with the other reference computes independently.
TEST(AnalysisMultinomial, SlopeCovarianceTransformsWithTheReference) {
  const auto v = volume_ladder(800, 40);
  const std::vector<std::span<const double>> samples(v.begin(), v.end());
  const auto fit = multinomial_q_lines(samples, 1);
  const auto other = multinomial_q_lines(samples, 2);
  ASSERT_TRUE(fit && other);
  const std::size_t n = v.size();
  ASSERT_EQ(fit->slope_covariance.size(), n * n);
  const auto c = [&](std::size_t k, std::size_t l) { return fit->slope_covariance[k * n + l]; };
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_EQ(c(1, k), 0.0);
    EXPECT_EQ(c(k, 1), 0.0);
    for (std::size_t l = 0; l < n; ++l) EXPECT_NEAR(c(k, l), c(l, k), 1e-12 * c(k, k)) << k << l;
  }
  for (const std::size_t k : {0, 1, 3}) {
    const double var = c(k, k) + c(2, 2) - 2.0 * c(k, 2);
    EXPECT_NEAR(std::pow(slope_stderr(*other, k), 2), var, 1e-6 * var) << k;
  }
  EXPECT_GT(c(0, 3), 0.0);  // two series against one reference share its sample
}

// End to end: the joint estimates agree with the pairwise ones well within the pairwise
// errors (same data, so the difference is much smaller than either error), their bootstrap
// errors are not larger, and both recover the known β_rel within 3 errors.
TEST(AnalysisMultinomial, JointAndPairwiseAgreeAndJointIsNoLessPrecise) {
  const nlohmann::json joint = to_json(analyze(ladder(), options_for(Method::kLogistic)));
  const nlohmann::json pair = to_json(analyze(ladder(), options_for(Method::kLogisticPairwise)));
  EXPECT_EQ(joint["method"], "logistic");
  EXPECT_EQ(pair["method"], "logistic-pairwise");
  for (const int beta : {3500, 6500, 8000}) {
    const auto& j = find(joint, label(beta));
    const auto& p = find(pair, label(beta));
    const double pj = j["beta_rel"].get<double>(), pp = p["beta_rel"].get<double>();
    const double sj = j["beta_rel_stderr"].get<double>(), sp = p["beta_rel_stderr"].get<double>();
    EXPECT_NEAR(pj, pp, 1.0 * sp) << beta;
    EXPECT_LT(sj, 1.15 * sp) << beta;
    EXPECT_NEAR(pj, beta - 5000.0, 3.0 * sj) << beta;
  }
}

// On canonical samples the β from the second reference are the primary ones shifted by
// β_R - β_P = 1500: the offset within 3 of its errors (plus, for the KDE, its smoothing
// shrink (h/σ)² ≈ 6 % at 1500 taps), and the spread consistent with a constant.
TEST(AnalysisReferences, CanonicalSeriesDifferOnlyByAConstant) {
  for (const Method m : {Method::kKde, Method::kLogistic}) {
    const auto r = analyze(ladder(), options_for(m));
    const nlohmann::json rj = to_json(r);
    ASSERT_TRUE(rj.contains("reference_consistency"));
    const auto& c = rj["reference_consistency"][0];
    ASSERT_FALSE(c.contains("error")) << c["error"];
    EXPECT_EQ(c["reference"], "b6500");
    EXPECT_EQ(c["method"], m == Method::kKde ? "kde" : "logistic-pairwise");
    const double bias = m == Method::kKde ? 0.06 * 1500 : 0.0;
    EXPECT_NEAR(c["offset"].get<double>(), 1500.0, 3.0 * c["offset_stderr"].get<double>() + bias);
    EXPECT_EQ(c["dof"], 2);  // b3500, b6500, b8000
    EXPECT_GT(c["p_value"].get<double>(), 0.05) << c.dump();
    EXPECT_TRUE(c["consistent_at_5pct"].get<bool>());
    EXPECT_LT(c["max_deviation_sigma"].get<double>(), 3.0);
  }
}

// A series that is not canonical: φ Gaussian, centred between the two references, twice
// as wide as the quadron samples. Its Q against each reference is a parabola, so the
// straight lines fitted over the two references' ranges have different slopes: d for it
// is about Δβ (σ_W/σ)² = 1500/4 m⁻² instead of 1500, some ten errors off. The series far
// away (β = 200000) overlaps neither reference and is named as skipped.
TEST(AnalysisReferences, ANonCanonicalSeriesIsFlaggedAndNonOverlappingOnesSkipped) {
  std::vector<SeriesInput> in = ladder();
  const double phi_mid = kEnsemble.grain_area / kEnsemble.mean_volume(5750);
  const double sigma_phi =
      phi_mid * phi_mid / kEnsemble.grain_area * std::sqrt(kEnsemble.volume_variance(5750));
  std::mt19937_64 rng(5);
  std::normal_distribution<double> wide(phi_mid, 2.0 * sigma_phi);
  std::vector<double> phi(1500);
  for (double& p : phi) p = wide(rng);
  in.push_back(series("wide", phi));
  in.push_back(series("far", kEnsemble.sample_phi(200000, 500, 9)));
  for (const Method m : {Method::kKde, Method::kLogistic}) {
    const auto r = analyze(in, options_for(m));
    const nlohmann::json rj = to_json(r);
    // The primary estimate leaves the far series out too (the joint fit takes only the
    // series that overlap the reference), with its own statistics kept.
    EXPECT_TRUE(find(rj, "far")["beta_rel"].is_null());
    EXPECT_TRUE(find(rj, "far")["phi_mean"].is_number());
    EXPECT_TRUE(find(rj, "wide")["beta_rel"].is_number());
    const auto& c = rj["reference_consistency"][0];
    ASSERT_FALSE(c.contains("error")) << c["error"];
    EXPECT_FALSE(c["consistent_at_5pct"].get<bool>()) << c.dump();
    EXPECT_LT(c["p_value"].get<double>(), 1e-3);
    EXPECT_EQ(c["max_deviation_series"], "wide") << c.dump(1);
    EXPECT_GT(c["max_deviation_sigma"].get<double>(), 3.0);
    ASSERT_EQ(c["skipped"].size(), 1u);
    EXPECT_EQ(c["skipped"][0]["name"], "far");
  }
}

TEST(AnalysisReferences, BadReferencesAreRejected) {
  const auto refusal = [](const AnalyzeOptions& o) {
    try {
      analyze(ladder(), o);
    } catch (const AnalysisOptionError& e) {
      EXPECT_EQ(e.field(), "references");
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  AnalyzeOptions o = options_for(Method::kKde);
  o.references = {"nope"};
  EXPECT_EQ(refusal(o), "no series is named 'nope'");
  o.references = {"b5000"};
  EXPECT_EQ(refusal(o), "'b5000' is the primary reference; give the others");
  o.references = {"b6500", "b6500"};
  EXPECT_EQ(refusal(o), "'b6500' is given twice");
}

// The test statistic itself, on numbers with a known covariance (a common part, as the
// shared references give, plus independent parts): under "one constant" its p-values are
// uniform, so about 5 % fall below 0.05 (400 trials, binomial s.e. 1.1 %; the covariance
// is estimated from 200 replicates, which inflates χ² by about (B-1)/(B-m)); with one
// value moved by 4 of its errors the test rejects.
TEST(AnalysisReferences, ConstantOffsetTestHasItsNominalSize) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> z(0.0, 1.0);
  const std::vector<double> own{1.0, 0.5, 2.0, 1.5};  // independent parts
  const double common = 3.0;
  auto draw = [&](std::vector<double>& d) {
    const double c = common * z(rng);
    for (std::size_t i = 0; i < own.size(); ++i) d[i] = 1500.0 + c + own[i] * z(rng);
  };
  int rejected = 0;
  const int trials = 400;
  std::vector<double> d(own.size());
  for (int t = 0; t < trials; ++t) {
    draw(d);
    std::vector<std::vector<double>> reps(own.size(), std::vector<double>(200));
    std::vector<double> x(own.size());
    for (std::size_t b = 0; b < 200; ++b) {
      draw(x);
      for (std::size_t i = 0; i < own.size(); ++i) reps[i][b] = x[i];
    }
    std::string error;
    const auto test = constant_offset_test(d, reps, &error);
    ASSERT_TRUE(test) << error;
    EXPECT_EQ(test->dof, 3);
    rejected += *test->p_value < 0.05 ? 1 : 0;
    if (t == 0) {
      d[2] += 4.0 * std::sqrt(own[2] * own[2] + common * common);
      const auto moved = constant_offset_test(d, reps, &error);
      ASSERT_TRUE(moved);
      EXPECT_LT(*moved->p_value, 0.01);
      EXPECT_EQ(moved->max_deviation_index, 2u);
    }
  }
  EXPECT_NEAR(rejected / static_cast<double>(trials), 0.05, 0.03);
}

}  // namespace
}  // namespace edwards::analysis
