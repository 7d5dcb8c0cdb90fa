#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "engine/analysis/analysis_json.h"
#include "engine/analysis/analyze.h"
#include "engine/analysis/quadron_ensemble.h"
#include "engine/analysis/stats.h"
#include "engine/analysis/tap_series.h"
#include "engine/analysis/transient.h"
#include "random_series.h"

namespace edwards::analysis {
namespace {

const QuadronEnsemble kEnsemble = QuadronEnsemble::from_packing_limits(73, 0.131, 0.81, 0.855);
const double kBeta0 = 5000.0;

SeriesInput quadron_series(const std::string& name, double beta, std::size_t taps,
                           std::uint64_t seed) {
  SeriesInput in;
  in.name = name;
  in.source = name + ".csv";
  in.phi = kEnsemble.sample_phi(beta, taps, seed);
  return in;
}

AnalyzeOptions options_for(Method method) {
  AnalyzeOptions o;
  o.reference = "b5000";
  o.grain_area = 0.131;
  o.method = method;
  o.bootstrap = 60;
  return o;
}

const nlohmann::json& find(const nlohmann::json& j, const std::string& name) {
  for (const auto& s : j["series"]) {
    if (s["name"] == name) return s;
  }
  throw std::runtime_error("no series " + name);
}

std::vector<SeriesInput> ladder() {
  return {quadron_series("b3500", 3500, 2500, 31), quadron_series("b5000", kBeta0, 2500, 32),
          quadron_series("b6500", 6500, 2500, 33), quadron_series("b8000", 8000, 2500, 34),
          quadron_series("b10000", 10000, 2500, 35)};
}

// End to end on exact canonical samples: every β_rel and ln_z_rel within 3 of its reported
// standard errors, and the quadron fit's N z̄/V_g = 73/0.131 and β0 = 5000 within 3 of
// theirs. With the logistic estimator (unbiased). The KDE estimator's β_rel are shrunk by
// about (h/σ)² ≈ 4.4 % at 2500 taps, which shrinks N z̄/V_g by as much (docs/analysis.md):
// there the test allows 3 standard errors plus that predicted bias.
class AnalysisAnalyzeKnownAnswer : public ::testing::TestWithParam<Method> {};

TEST_P(AnalysisAnalyzeKnownAnswer, RecoversBetaLnZAndQuadronParameters) {
  const AnalysisResult r = analyze(ladder(), options_for(GetParam()));
  const nlohmann::json rj = to_json(r);
  ASSERT_FALSE(r.error);
  const double bias = GetParam() == Method::kKde ? 1.06 * 1.06 * std::pow(2500.0, -0.4) : 0.0;
  for (const double beta : {3500.0, 6500.0, 8000.0, 10000.0}) {
    const auto& s = find(rj, "b" + std::to_string(static_cast<int>(beta)));
    ASSERT_FALSE(s.contains("error")) << s["error"];
    const double want = beta - kBeta0;
    const double want_ln_z = kEnsemble.log_partition(beta) - kEnsemble.log_partition(kBeta0);
    EXPECT_NEAR(s["beta_rel"].get<double>(), want,
                3.0 * s["beta_rel_stderr"].get<double>() + bias * std::abs(want))
        << s["name"];
    EXPECT_NEAR(s["ln_z_rel"].get<double>(), want_ln_z,
                3.0 * s["ln_z_rel_stderr"].get<double>() + bias * std::abs(want_ln_z))
        << s["name"];
  }
  const auto& q = rj["ideal_quadron"];
  ASSERT_FALSE(q.is_null()) << rj.value("ideal_quadron_error", "");
  const double a = 73 / 0.131;
  EXPECT_NEAR(q["nz_over_vg"].get<double>(), a,
              3.0 * q["nz_over_vg_stderr"].get<double>() + bias * a);
  EXPECT_NEAR(q["beta0"].get<double>(), kBeta0,
              3.0 * q["beta0_stderr"].get<double>() + bias * kBeta0);
  // Predicted σ_φ (eq. (volflukbetarelation)) against the measured one: within the
  // autocorrelation-corrected 95 % interval widened by the parameter error (10 %).
  for (const auto& s : rj["series"]) {
    const double lo = s["phi_std_ci95_autocorr"][0].get<double>();
    const double hi = s["phi_std_ci95_autocorr"][1].get<double>();
    const double pred = s["phi_std_predicted"].get<double>();
    EXPECT_GT(pred, 0.9 * lo) << s["name"];
    EXPECT_LT(pred, 1.1 * hi) << s["name"];
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, AnalysisAnalyzeKnownAnswer,
                         ::testing::Values(Method::kKde, Method::kLogistic));

// --discard auto: each series drops its own transient by MSER-5, as mser_transient finds it, and
// the document says so.
TEST(AnalysisAnalyze, DiscardTransientDropsEachSeriesOwnMserTransient) {
  std::vector<SeriesInput> in = ladder();
  // A transient of 30 σ over the first ~40 taps of the second series only.
  const double sigma = 0.003;
  for (std::size_t t = 0; t < in[1].phi.size(); ++t) {
    in[1].phi[t] -= 30.0 * sigma * std::exp(-static_cast<double>(t) / 10.0);
  }
  AnalyzeOptions o = options_for(Method::kKde);
  o.discard_transient = true;
  o.bootstrap = 10;
  const AnalysisResult r = analyze(in, o);
  const nlohmann::json j = to_json(r);
  EXPECT_EQ(j["discard_rule"], "mser-5");
  for (std::size_t i = 0; i < in.size(); ++i) {
    const std::size_t expected = mser_transient(in[i].phi).discard;
    EXPECT_EQ(r.series[i].discarded, expected) << in[i].name;
    EXPECT_EQ(j["series"][i]["discarded"], expected);
    EXPECT_EQ(r.series[i].n, in[i].phi.size() - expected);
  }
  EXPECT_GE(r.series[1].discarded, 30U) << "the transient is dropped";
  EXPECT_EQ(to_json(analyze(in, options_for(Method::kKde)))["discard_rule"], "fixed");
}

TEST(AnalysisAnalyze, OutputHasTheInterfaceKeysAndNoNonFiniteNumbers) {
  AnalyzeOptions o = options_for(Method::kKde);
  o.curves = true;
  o.discard = 10;
  o.bootstrap = 10;  // only the keys are checked here
  const AnalysisResult r = analyze(ladder(), o);
  const nlohmann::json j = to_json(r);
  for (const char* key : {"reference", "grain_area", "series", "ideal_quadron"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key : {"nz_over_vg", "nz_over_vg_stderr", "beta0", "beta0_stderr", "phi_rlp",
                          "phi_rcp", "residual_rms"}) {
    EXPECT_TRUE(j["ideal_quadron"].contains(key)) << key;
  }
  for (const auto& s : j["series"]) {
    EXPECT_EQ(s["n"], 2490);
    EXPECT_EQ(s["discarded"], 10);
    for (const char* key : {"name", "n", "phi_mean", "phi_mean_ci95", "phi_std", "phi_std_ci95",
                            "normality", "overlap", "beta_rel", "ln_z_rel", "density"}) {
      EXPECT_TRUE(s.contains(key)) << key;
    }
    for (const char* key : {"test", "statistic", "dof", "p_value", "rejected_at_5pct"}) {
      EXPECT_TRUE(s["normality"].contains(key)) << key;
    }
    if (s["name"] == "b5000") {
      EXPECT_TRUE(s["overlap"].is_null());
      EXPECT_EQ(s["beta_rel"], 0.0);
      EXPECT_FALSE(s.contains("q_curve"));
    } else {
      for (const char* key :
           {"slope", "slope_stderr", "intercept", "intercept_stderr", "r2", "v_range", "points"}) {
        EXPECT_TRUE(s["overlap"].contains(key)) << key;
      }
      EXPECT_EQ(s["q_curve"]["v"].size(), s["q_curve"]["q"].size());
      EXPECT_EQ(s["beta_rel"].get<double>(), -s["overlap"]["slope"].get<double>());
      EXPECT_EQ(s["ln_z_rel"].get<double>(), -s["overlap"]["intercept"].get<double>());
    }
  }
  const std::string text = j.dump();
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text.find("inf"), std::string::npos);
}

// "a b c" as {"a", "b", "c"}.
std::set<std::string> words(const std::string& text) {
  std::istringstream in(text);
  std::set<std::string> w;
  for (std::string word; in >> word;) w.insert(word);
  return w;
}

std::set<std::string> keys(const nlohmann::json& j) {
  std::set<std::string> k;
  for (const auto& [key, value] : j.items()) k.insert(key);
  return k;
}

// to_json prints the typed result as the documented document: exactly these keys (the
// `edwards analyze --json` of before the typed result, checked byte for byte then), with the
// typed values.
TEST(AnalysisAnalyze, ToJsonHasTheDocumentsKeysOnARealAnalysis) {
  std::vector<SeriesInput> in = ladder();
  for (auto& s : in) s.protocol = "negative_g";
  in.push_back(quadron_series("short", 6000, 30, 40));
  in.push_back(quadron_series("far", 200000, 500, 41));
  SeriesInput unreadable;
  unreadable.name = "broken";
  unreadable.source = "broken.csv";
  unreadable.error = "broken.csv: the header has no 'phi' column";
  in.push_back(unreadable);
  AnalyzeOptions o = options_for(Method::kKde);
  o.grain_area.reset();
  o.test_area = 0.16;
  o.references = {"b6500"};
  o.curves = true;
  o.bootstrap = 10;
  const AnalysisResult r = analyze(in, o);
  const nlohmann::json j = to_json(r);
  using Keys = std::set<std::string>;
  EXPECT_EQ(keys(j), (Keys{"bootstrap", "discard_rule", "discarded", "grain_area",
                           "grain_area_source", "ideal_quadron", "kernel", "method", "phi_rcp",
                           "phi_rlp", "protocol_independence", "reference", "reference_consistency",
                           "series", "test_area", "warnings"}));
  EXPECT_EQ(
      keys(j["ideal_quadron"]),
      (Keys{"beta0", "beta0_stderr", "chi2", "covariance_nz_beta0", "curve", "dof", "errors",
            "nz_over_vg", "nz_over_vg_stderr", "phi_rcp", "phi_rlp", "points", "residual_rms"}));
  EXPECT_EQ(
      keys(j["reference_consistency"][0]),
      (Keys{"chi2", "consistent_at_5pct", "dof", "max_deviation_series", "max_deviation_sigma",
            "method", "offset", "offset_stderr", "p_value", "primary_reference", "reference",
            "replicates", "rms_deviation_sigma", "series", "skipped"}));
  const Keys statistics = words(
      "blocking n n_eff n_eff_var normality phi_mean phi_mean_ci95 phi_mean_ci95_autocorr "
      "phi_mean_ci95_blocking phi_std phi_std_ci95 phi_std_ci95_autocorr phi_std_ci95_blocking "
      "precision taps_needed tau_int tau_int_var");
  auto with = [](Keys a, const Keys& b) {
    a.insert(b.begin(), b.end());
    return a;
  };
  const Keys own{"name", "path", "discarded"};
  const Keys compared{"overlap", "beta_rel", "ln_z_rel"};
  const Keys estimate{"beta_rel_stderr", "ln_z_rel_stderr"};
  const Keys predicted{"beta", "phi_mean_predicted", "phi_std_predicted", "ln_z_rel_predicted"};
  const Keys fitted = with(with(with(with(with(own, statistics), compared), estimate), predicted),
                           {"protocol", "density"});
  EXPECT_EQ(keys(find(j, "b5000")), fitted);
  EXPECT_EQ(keys(find(j, "b6500")), with(fitted, {"q_curve"}));
  EXPECT_EQ(keys(find(j, "far")),
            with(with(with(own, statistics), compared), {"density", "error"}));
  EXPECT_EQ(keys(find(j, "short")), with(with(own, compared), {"n", "error"}));
  EXPECT_EQ(keys(find(j, "broken")), with(with(own, compared), {"error"}));

  // The document's numbers are the typed ones.
  const SeriesResult& b6500 = r.series[2];
  ASSERT_EQ(b6500.name, "b6500");
  ASSERT_TRUE(b6500.compactivity);
  EXPECT_EQ(find(j, "b6500")["beta_rel"].get<double>(), b6500.compactivity->beta_rel);
  EXPECT_EQ(find(j, "b6500")["phi_std"].get<double>(), b6500.statistics->summary.std);
  EXPECT_EQ(j["grain_area"].get<double>(), *r.grain_area);
  ASSERT_TRUE(r.ideal_quadron);
  EXPECT_EQ(j["ideal_quadron"]["nz_over_vg"].get<double>(), r.ideal_quadron->nz_over_vg);
  EXPECT_EQ(find(j, "short")["error"].get<std::string>(), *r.series[5].error);

  // The reference too short: the document says why, and nothing relative to it exists.
  in[1].phi.resize(20);
  const AnalysisResult unusable = analyze(in, o);
  ASSERT_TRUE(unusable.error);
  const nlohmann::json u = to_json(unusable);
  EXPECT_EQ(keys(u),
            (Keys{"bootstrap", "discard_rule", "discarded", "error", "grain_area", "ideal_quadron",
                  "kernel", "method", "phi_rcp", "phi_rlp", "reference", "series", "warnings"}));
  EXPECT_TRUE(u["grain_area"].is_null());
  EXPECT_EQ(keys(find(u, "b6500")),
            with(with(own, statistics), {"protocol", "density", "warnings"}));
  EXPECT_EQ(keys(find(u, "b5000")), with(own, {"protocol", "n", "error", "warnings"}));
}

// The model curve of --curves (edwards plot draws it) covers every series' beta and passes
// through each series' predictions.
TEST(AnalysisAnalyze, CurvesGiveTheQuadronModelThroughThePredictions) {
  AnalyzeOptions o = options_for(Method::kKde);
  o.curves = true;
  o.bootstrap = 10;
  const nlohmann::json j = to_json(analyze(ladder(), o));
  ASSERT_TRUE(j["ideal_quadron"].is_object());
  const auto& c = j["ideal_quadron"]["curve"];
  const auto beta = c["beta"].get<std::vector<double>>();
  const auto phi = c["phi_mean"].get<std::vector<double>>();
  const auto std_phi = c["phi_std"].get<std::vector<double>>();
  const auto ln_z = c["ln_z_rel"].get<std::vector<double>>();
  ASSERT_EQ(beta.size(), 100u);
  ASSERT_EQ(phi.size(), 100u);
  ASSERT_EQ(std_phi.size(), 100u);
  ASSERT_EQ(ln_z.size(), 100u);
  EXPECT_TRUE(std::is_sorted(beta.begin(), beta.end()));
  EXPECT_GT(beta.front(), 0.0);
  EXPECT_TRUE(std::is_sorted(phi.begin(), phi.end()));  // denser at larger beta
  for (const auto& s : j["series"]) {
    const double b = s["beta"].get<double>();
    ASSERT_GT(b, beta.front()) << s["name"];
    ASSERT_LT(b, beta.back()) << s["name"];
    const std::size_t k =
        static_cast<std::size_t>(std::upper_bound(beta.begin(), beta.end(), b) - beta.begin() - 1);
    const double t = (b - beta[k]) / (beta[k + 1] - beta[k]);
    auto at = [&](const std::vector<double>& y) { return y[k] + t * (y[k + 1] - y[k]); };
    const double dphi = phi[k + 1] - phi[k];
    EXPECT_NEAR(at(phi), s["phi_mean_predicted"].get<double>(), std::abs(dphi)) << s["name"];
    EXPECT_NEAR(at(std_phi), s["phi_std_predicted"].get<double>(),
                std::abs(std_phi[k + 1] - std_phi[k]) + 1e-12)
        << s["name"];
    EXPECT_NEAR(at(ln_z), s["ln_z_rel_predicted"].get<double>(),
                std::abs(ln_z[k + 1] - ln_z[k]) + 1e-9)
        << s["name"];
  }
  o.curves = false;
  EXPECT_FALSE(to_json(analyze(ladder(), o))["ideal_quadron"].contains("curve"));
}

TEST(AnalysisAnalyze, TestAreaSetsGrainAreaFromTheReference) {
  AnalyzeOptions o = options_for(Method::kLogistic);
  o.grain_area.reset();
  o.test_area = 0.16;
  o.bootstrap = 5;
  const AnalysisResult r = analyze(ladder(), o);
  const nlohmann::json rj = to_json(r);
  EXPECT_DOUBLE_EQ(rj["grain_area"].get<double>(),
                   0.16 * find(rj, "b5000")["phi_mean"].get<double>());
}

TEST(AnalysisAnalyze, BadSeriesAreReportedAndTheOthersStillAnalysed) {
  std::vector<SeriesInput> in = ladder();
  in.push_back(quadron_series("short", 6000, 30, 40));
  in.push_back(quadron_series("far", 200000, 500, 41));  // φ near φ_rcp, no overlap
  SeriesInput unreadable;
  unreadable.name = "broken";
  unreadable.source = "broken.csv";
  unreadable.error = "broken.csv: the header has no 'phi' column";
  in.push_back(unreadable);
  AnalyzeOptions o = options_for(Method::kKde);
  o.bootstrap = 5;
  const AnalysisResult r = analyze(in, o);
  const nlohmann::json rj = to_json(r);
  ASSERT_FALSE(r.error);
  const auto& s = find(rj, "short");
  EXPECT_NE(s["error"].get<std::string>().find("at least 50"), std::string::npos);
  EXPECT_NE(s["error"].get<std::string>().find("short.csv"), std::string::npos);
  const auto& f = find(rj, "far");
  EXPECT_NE(f["error"].get<std::string>().find("does not overlap"), std::string::npos);
  EXPECT_TRUE(f["beta_rel"].is_null());
  EXPECT_TRUE(f.contains("phi_mean"));  // its own statistics are still there
  EXPECT_NE(find(rj, "broken")["error"].get<std::string>().find("phi"), std::string::npos);
  EXPECT_TRUE(find(rj, "b6500")["beta_rel"].is_number());
  EXPECT_FALSE(rj["ideal_quadron"].is_null());
  EXPECT_EQ(rj["ideal_quadron"]["points"], 5);
}

// A series whose taps are correlated (AR(1), τ_int ≈ 2.8) is warned that its bootstrap errors
// are too small (block_bootstrap_variance_bias below −10 %); the independent taps of the ladder
// (τ_int ≈ 0.5) are not.
TEST(AnalysisAnalyze, CorrelatedTapsAreWarnedOfTheBlockBootstrapsBias) {
  std::vector<SeriesInput> in = ladder();
  const double w = kEnsemble.mean_volume(6000.0);
  const double phi = kEnsemble.grain_area / w;
  const double sd = phi * std::sqrt(kEnsemble.volume_variance(6000.0)) / w;
  std::mt19937_64 rng(77);
  SeriesInput slow;
  slow.name = "slow";
  slow.source = "slow.csv";
  for (const double x : test_support::ar1_sample(2500, 0.7, rng)) slow.phi.push_back(phi + sd * x);
  in.push_back(slow);
  AnalyzeOptions o = options_for(Method::kLogistic);
  o.bootstrap = 5;
  const nlohmann::json rj = to_json(analyze(in, o));
  // A series' warnings are there only when it has some.
  const auto warnings = [&](const std::string& name) {
    return find(rj, name).value("warnings", nlohmann::json::array());
  };
  const auto warned = [&](const std::string& name) {
    for (const auto& text : warnings(name)) {
      if (text.get<std::string>().starts_with("block_bootstrap_bias: ")) return true;
    }
    return false;
  };
  EXPECT_TRUE(warned("slow")) << warnings("slow").dump();
  EXPECT_GT(find(rj, "slow")["tau_int"].get<double>(), 1.5);
  for (const char* name : {"b3500", "b5000", "b6500", "b8000", "b10000"}) {
    EXPECT_FALSE(warned(name)) << name << ": " << warnings(name).dump();
  }
}

// The server's mode: a series the data do not let the analysis use is an error naming it.
TEST(AnalysisAnalyze, EverySeriesThrowsNamingTheFirstThatCannotBeAnalysed) {
  AnalyzeOptions o = options_for(Method::kKde);
  o.bootstrap = 5;
  o.every_series = true;
  const auto refused = [&](SeriesInput extra) -> SeriesNotAnalysable {
    std::vector<SeriesInput> in = ladder();
    in.push_back(std::move(extra));
    try {
      analyze(in, o);
    } catch (const SeriesNotAnalysable& e) {
      return e;
    }
    ADD_FAILURE() << "no SeriesNotAnalysable";
    return {"", ""};
  };
  const SeriesNotAnalysable short_series = refused(quadron_series("short", 6000, 30, 40));
  EXPECT_EQ(short_series.series(), "short");
  EXPECT_NE(std::string(short_series.what()).find("at least 50"), std::string::npos);
  const SeriesNotAnalysable far = refused(quadron_series("far", 200000, 500, 41));
  EXPECT_EQ(far.series(), "far");
  EXPECT_NE(std::string(far.what()).find("does not overlap"), std::string::npos);
  SeriesInput constant = quadron_series("constant", 6000, 100, 42);
  std::fill(constant.phi.begin(), constant.phi.end(), 0.83);
  EXPECT_EQ(refused(constant).series(), "constant");
  // Equal values whose mean rounds (60 × 0.81: σ ≈ 1e-16, not 0) are constant too, not a
  // failed kernel density further on.
  SeriesInput nearly = quadron_series("nearly", 6000, 60, 44);
  std::fill(nearly.phi.begin(), nearly.phi.end(), 0.81);
  ASSERT_GT(standard_deviation(nearly.phi), 0.0)
      << "the case this checks: rounding leaves a spread";
  const SeriesNotAnalysable n = refused(nearly);
  EXPECT_EQ(n.series(), "nearly");
  EXPECT_NE(std::string(n.what()).find("phi is constant"), std::string::npos) << n.what();
  o.method = Method::kLogistic;  // the joint fit leaves a separate series out the same way
  EXPECT_EQ(refused(quadron_series("far", 200000, 500, 41)).series(), "far");
  EXPECT_NO_THROW(analyze(ladder(), o));
}

// A φ that is not a volume fraction (an empty test square measures 0) makes its series
// unusable whatever more taps come: reported, never thrown, also in the server's mode, so
// the other series are analysed as `edwards analyze` does with such a file.
TEST(AnalysisAnalyze, APhiThatIsNotAVolumeFractionIsReportedEvenWithEverySeries) {
  AnalyzeOptions o = options_for(Method::kKde);
  o.bootstrap = 5;
  o.every_series = true;
  std::vector<SeriesInput> in = ladder();
  SeriesInput zero = quadron_series("zero", 6000, 100, 43);
  zero.phi[6] = 0.0;
  in.push_back(zero);
  SeriesInput nan = quadron_series("nan", 6000, 100, 44);
  nan.phi[0] = std::nan("");
  in.push_back(nan);
  const AnalysisResult r = analyze(in, o);
  ASSERT_FALSE(r.error);
  EXPECT_EQ(r.series[5].error, "series 'zero' (zero.csv): tap 7: 0 is not positive");
  EXPECT_EQ(r.series[6].error, "series 'nan' (nan.csv): tap 1: 'nan' is not finite");
  EXPECT_FALSE(r.series[5].statistics);
  EXPECT_TRUE(r.series[2].compactivity);
  ASSERT_TRUE(r.ideal_quadron);
  EXPECT_EQ(r.ideal_quadron->points, 5);

  o.reference = "zero";
  const AnalysisResult no_reference = analyze(in, o);
  ASSERT_TRUE(no_reference.error);
  EXPECT_NE(no_reference.error->find("tap 7: 0 is not positive"), std::string::npos);
}

TEST(AnalysisAnalyze, UnusableReferenceIsNotUsable) {
  std::vector<SeriesInput> in = ladder();
  in[1].phi.resize(20);
  const AnalysisResult r = analyze(in, options_for(Method::kKde));
  const nlohmann::json rj = to_json(r);
  EXPECT_TRUE(r.error);
  EXPECT_NE(rj["error"].get<std::string>().find("b5000"), std::string::npos);
  EXPECT_TRUE(find(rj, "b6500").contains("phi_mean"));
}

// Each inconsistent option is an AnalysisOptionError naming it, with a message that does not:
// the command line names the flag, the server the request's field.
TEST(AnalysisAnalyze, InconsistentOptionsNameTheirField) {
  const auto refusal = [](const std::vector<SeriesInput>& in, const AnalyzeOptions& o) {
    try {
      analyze(in, o);
    } catch (const AnalysisOptionError& e) {
      EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();
      return e.field() + ": " + e.what();
    }
    return std::string("accepted");
  };
  AnalyzeOptions o = options_for(Method::kKde);
  o.reference = "nope";
  EXPECT_EQ(refusal(ladder(), o), "reference: no series is named 'nope'");
  std::vector<SeriesInput> twice = ladder();
  twice.push_back(twice[0]);
  EXPECT_EQ(refusal(twice, options_for(Method::kKde)), "series: the name 'b3500' is given twice");
  o = options_for(Method::kKde);
  o.test_area = 0.16;
  EXPECT_EQ(refusal(ladder(), o), "grain_area: give exactly one of grain_area and test_area");
  o.grain_area.reset();
  o.test_area = -1.0;
  EXPECT_EQ(refusal(ladder(), o), "test_area: must be a positive number");
  o = options_for(Method::kKde);
  o.grain_area = 0.0;
  EXPECT_EQ(refusal(ladder(), o), "grain_area: must be a positive number");
  o = options_for(Method::kKde);
  o.limits = {0.86, 0.85};
  EXPECT_EQ(refusal(ladder(), o), "limits: need 0 < phi_rlp < phi_rcp");
}

TEST(AnalysisTapSeries, ParsesThePhiColumnAndNamesBadFields) {
  const TapSeries t = parse_tap_series_csv(
      "tap,phi,phi_left,phi_right,kinetic_energy,at_rest\n1,0.81,0,0,0,1\n2,0.82,0,0,0,0\n\n",
      "x.csv");
  EXPECT_EQ(t.phi, (std::vector<double>{0.81, 0.82}));
  EXPECT_EQ(t.not_at_rest, 1u);
  auto message = [](const std::string& text) {
    try {
      parse_tap_series_csv(text, "x.csv");
    } catch (const TapSeriesError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("tap,density\n1,0.8\n").find("no 'phi' column"), std::string::npos);
  EXPECT_NE(message("tap,phi\n1,0.8\n2,nan\n").find("line 3, field 'phi'"), std::string::npos);
  EXPECT_NE(message("tap,phi\n1,inf\n").find("not finite"), std::string::npos);
  EXPECT_NE(message("tap,phi\n1,\n").find("empty"), std::string::npos);
  EXPECT_NE(message("tap,phi\n1,0.8x\n").find("not a number"), std::string::npos);
  EXPECT_NE(message("tap,phi\n1\n").find("missing"), std::string::npos);
  EXPECT_NE(message("").find("empty file"), std::string::npos);
}

}  // namespace
}  // namespace edwards::analysis
