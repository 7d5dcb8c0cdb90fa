// server/analysis_proto: the Analysis message of a real analysis carries the typed result's
// numbers (no document keys read back) and the document itself.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "engine/analysis/analysis_json.h"
#include "engine/analysis/analyze.h"
#include "engine/analysis/quadron_ensemble.h"
#include "server/analysis_proto.h"

namespace edwards::server {
namespace {

using namespace edwards::analysis;

std::vector<SeriesInput> quadron_ladder() {
  const QuadronEnsemble e = QuadronEnsemble::from_packing_limits(73, 0.131, 0.81, 0.855);
  std::vector<SeriesInput> in;
  std::uint64_t seed = 50;
  for (const double beta : {4000.0, 5000.0, 6500.0}) {
    SeriesInput s;
    s.name = "jobs/" + std::to_string(static_cast<int>(beta));
    s.source = s.name;
    s.phi = e.sample_phi(beta, 400, seed++);
    in.push_back(std::move(s));
  }
  SeriesInput short_series;
  short_series.name = short_series.source = "jobs/short";
  short_series.phi = e.sample_phi(5500, 20, seed);
  in.push_back(std::move(short_series));
  return in;
}

TEST(AnalysisProto, FieldsComeFromTheTypedResult) {
  AnalyzeOptions o;
  o.reference = "jobs/5000";
  o.test_area = 0.16;
  o.bootstrap = 20;
  const AnalysisResult r = analyze(quadron_ladder(), o);
  ASSERT_FALSE(r.error);
  v1::Analysis a;
  to_proto(r, &a);
  EXPECT_EQ(nlohmann::json::parse(a.json()), to_json(r));
  EXPECT_EQ(a.reference(), "jobs/5000");
  ASSERT_TRUE(a.has_grain_area());
  EXPECT_EQ(a.grain_area(), *r.grain_area);
  ASSERT_EQ(a.series_size(), 4);
  for (int i = 0; i < 3; ++i) {
    const SeriesResult& s = r.series[static_cast<std::size_t>(i)];
    const v1::SeriesAnalysis& p = a.series(i);
    EXPECT_EQ(p.name(), s.name);
    EXPECT_EQ(p.n(), 400);
    EXPECT_EQ(p.phi_mean(), s.statistics->summary.mean);
    EXPECT_EQ(p.phi_std(), s.statistics->summary.std);
    ASSERT_TRUE(p.has_beta_rel()) << s.name;
    EXPECT_EQ(p.beta_rel(), s.compactivity->beta_rel);
    EXPECT_EQ(p.beta_rel_stderr(), s.compactivity->beta_rel_stderr);
    EXPECT_TRUE(p.error().empty());
  }
  EXPECT_EQ(a.series(1).beta_rel(), 0.0);  // the reference
  EXPECT_GT(a.series(2).beta_rel(), 0.0);  // denser than the reference
  const v1::SeriesAnalysis& short_series = a.series(3);
  EXPECT_EQ(short_series.n(), 20);
  EXPECT_FALSE(short_series.has_phi_mean());
  EXPECT_FALSE(short_series.has_beta_rel());
  EXPECT_EQ(short_series.error(), *r.series[3].error);
  ASSERT_TRUE(r.ideal_quadron);
  ASSERT_TRUE(a.has_ideal_quadron());
  EXPECT_EQ(a.ideal_quadron().nz_over_vg(), r.ideal_quadron->nz_over_vg);
  EXPECT_EQ(a.ideal_quadron().nz_over_vg_stderr(), r.ideal_quadron->nz_over_vg_stderr);
  EXPECT_EQ(a.ideal_quadron().beta0(), r.ideal_quadron->beta0);
  EXPECT_EQ(a.ideal_quadron().beta0_stderr(), r.ideal_quadron->beta0_stderr);
}

TEST(AnalysisProto, AnUnusableReferenceLeavesTheRelativeFieldsUnset) {
  AnalyzeOptions o;
  o.reference = "jobs/short";
  o.test_area = 0.16;
  o.bootstrap = 5;
  const AnalysisResult r = analyze(quadron_ladder(), o);
  ASSERT_TRUE(r.error);
  v1::Analysis a;
  to_proto(r, &a);
  EXPECT_FALSE(a.has_grain_area());  // V_g needs the reference's mean
  EXPECT_FALSE(a.has_ideal_quadron());
  ASSERT_EQ(a.series_size(), 4);
  EXPECT_TRUE(a.series(0).has_phi_mean());
  EXPECT_FALSE(a.series(0).has_beta_rel());
}

}  // namespace
}  // namespace edwards::server
