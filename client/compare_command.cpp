// `edwards compare A.csv B.csv`: do two tap series come from the same steady state? The
// paper's time-step check (one point at two time steps), or any pair of points: Welch's t for
// the mean, F for the variance, Kolmogorov–Smirnov for the shape, with p-values, on effective
// sample sizes (engine/analysis/two_sample.h, docs/analysis.md "Comparing two series").
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "client/commands.h"
#include "client/discard_option.h"
#include "engine/analysis/tap_series.h"
#include "engine/analysis/transient.h"
#include "engine/analysis/two_sample.h"

namespace edwards::cli {
namespace {

struct CompareArgs {
  std::string files[2];
  DiscardOption discard;
  bool json = false;
};

struct Side {
  analysis::TapSeries series;
  std::size_t discarded = 0;
  bool settled = true;
};

int compare(const CompareArgs& a) {
  const std::size_t fixed = a.discard.taps;
  const bool automatic = a.discard.transient;
  Side side[2];
  for (int k = 0; k < 2; ++k) {
    try {
      side[k].series = analysis::read_tap_series_csv(a.files[k]);
    } catch (const analysis::TapSeriesError& e) {
      std::fprintf(stderr, "edwards: %s\n", e.what());
      return 2;
    }
    const std::vector<double>& phi = side[k].series.phi;
    if (automatic) {
      const analysis::TransientEstimate t = analysis::mser_transient(phi);
      side[k].discarded = t.discard;
      side[k].settled = t.settled;
    } else {
      side[k].discarded = std::min(fixed, phi.size());
    }
  }
  analysis::TwoSampleComparison c;
  try {
    auto kept = [&](int k) {
      const std::vector<double>& phi = side[k].series.phi;
      return std::span<const double>(phi).subspan(side[k].discarded);
    };
    c = analysis::compare_two_samples(kept(0), kept(1));
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "edwards: %s (after discarding)\n", e.what());
    return 2;
  }
  if (a.json) {
    nlohmann::json out;
    for (int k = 0; k < 2; ++k) {
      out["series"].push_back({{"source", a.files[k]},
                               {"taps", side[k].series.phi.size()},
                               {"discarded", side[k].discarded},
                               {"discard_rule", automatic ? "mser-5" : "fixed"},
                               {"settled", side[k].settled},
                               {"not_at_rest", side[k].series.not_at_rest},
                               {"n_eff", c.n_eff[k]},
                               {"n_eff_var", c.n_eff_var[k]}});
    }
    out["mean_difference"] = c.mean_difference;
    out["std_ratio"] = c.std_ratio;
    out["mean"] = {{"t", c.mean.statistic}, {"dof", c.mean_dof}, {"p_value", c.mean.p_value}};
    out["variance"] = {{"F", c.variance.statistic}, {"p_value", c.variance.p_value}};
    out["shape"] = {{"D", c.shape.statistic}, {"p_value", c.shape.p_value}};
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  for (int k = 0; k < 2; ++k) {
    std::printf("%s: %zu taps, %zu discarded (%s%s), n_eff %.1f\n", a.files[k].c_str(),
                side[k].series.phi.size(), side[k].discarded, automatic ? "MSER-5" : "fixed",
                side[k].settled ? "" : ", no steady state found in the first half", c.n_eff[k]);
  }
  std::printf("mean:     difference %+.6f, Welch t = %.3f (%.1f dof), p = %.4f\n",
              c.mean_difference, c.mean.statistic, c.mean_dof, c.mean.p_value);
  std::printf("variance: std ratio %.4f, F = %.4f, p = %.4f\n", c.std_ratio, c.variance.statistic,
              c.variance.p_value);
  std::printf("shape:    Kolmogorov-Smirnov D = %.4f on the standardised series, p = %.4f\n",
              c.shape.statistic, c.shape.p_value);
  return 0;
}

}  // namespace

void add_compare_command(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "two tap series from the same steady state? mean, variance and shape tests");
  cmd->add_option("A", a->files[0], "tap CSV (a phi column)")->required();
  cmd->add_option("B", a->files[1], "tap CSV (a phi column)")->required();
  add_discard_option(cmd, a->discard);
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([a] { throw CLI::RuntimeError(compare(*a)); });
}

}  // namespace edwards::cli
