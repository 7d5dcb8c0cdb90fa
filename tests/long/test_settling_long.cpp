// Long: adaptive and fixed settling give the same phi distribution on the same scene within
// statistical error, and adaptive needs fewer steps. Run with `ctest -L long` (~20 min).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/analysis/stats.h"
#include "engine/experiment/build_world.h"
#include "engine/experiment/tapping.h"

namespace edwards {
namespace {

struct Series {
  std::vector<double> phi;
  std::uint64_t relaxation_steps = 0;
  int not_at_rest = 0;
};

Series run(SettleMode settle, int taps) {
  Scene s = load_scene_file(std::string(EDWARDS_SOURCE_DIR) + "/scenes/small/negative-g.json");
  s.protocol.settle = settle;
  s.protocol.taps = taps;
  s.protocol.period = 3.0;  // the paper's
  World w = build_world(s);
  TappingRun r(s, w);
  Series out;
  TappingOptions o;
  o.on_tap = [&](const TapRecord& t) {
    if (t.tap > 5) out.phi.push_back(t.phi);  // the transient (paper: < 10 taps)
    if (!t.at_rest) ++out.not_at_rest;
  };
  EXPECT_EQ(r.run(o), RunOutcome::kFinished);
  out.relaxation_steps = r.relaxation_steps();
  return out;
}

TEST(SettlingLong, AdaptiveAndFixedGiveTheSamePhiDistribution) {
  const int taps = 120;
  const Series fixed = run(SettleMode::kFixed, taps);
  const Series adaptive = run(SettleMode::kAdaptive, taps);
  const analysis::SeriesStatistics f = analysis::series_statistics(fixed.phi);
  const analysis::SeriesStatistics a = analysis::series_statistics(adaptive.phi);
  // Means: difference within 3 combined standard errors (autocorrelation-corrected).
  const double se =
      std::hypot(f.mean_ci95_autocorr.half_width(), a.mean_ci95_autocorr.half_width()) / 1.96;
  EXPECT_LT(std::abs(f.mean - a.mean), 3.0 * se)
      << "fixed " << f.mean << " adaptive " << a.mean << " se " << se;
  // Widths: the ratio within 3 combined relative errors of sigma.
  const double rel = std::hypot(f.std_ci95_autocorr.half_width() / f.std,
                                a.std_ci95_autocorr.half_width() / a.std) /
                     1.96;
  EXPECT_LT(std::abs(std::log(f.std / a.std)), 3.0 * rel)
      << "fixed " << f.std << " adaptive " << a.std;
  // And adaptive relaxes for less time.
  EXPECT_LT(adaptive.relaxation_steps, fixed.relaxation_steps);
  RecordProperty("fixed_relaxation_steps", static_cast<int>(fixed.relaxation_steps));
  RecordProperty("adaptive_relaxation_steps", static_cast<int>(adaptive.relaxation_steps));
}

}  // namespace
}  // namespace edwards
