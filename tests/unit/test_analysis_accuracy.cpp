// Measures bias and spread of the two estimators of β - β_ref and ln Z - ln Z_ref on exact
// ideal-quadron samples. Disabled by default (about a minute); docs/analysis.md quotes it:
//   build/bin/edwards_unit_tests --gtest_also_run_disabled_tests
//     --gtest_filter='AnalysisAccuracy.DISABLED_*'
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "engine/analysis/logistic.h"
#include "engine/analysis/multinomial_logistic.h"
#include "engine/analysis/overlap_histogram.h"
#include "engine/analysis/quadron_ensemble.h"

namespace edwards::analysis {
namespace {

struct Summary {
  double mean_error = 0.0, spread = 0.0, mean_stderr = 0.0;
};

Summary summarise(const std::vector<double>& est, const std::vector<double>& se, double truth) {
  Summary s;
  const double n = static_cast<double>(est.size());
  double m = 0.0;
  for (const double e : est) m += e / n;
  for (const double e : est) s.spread += (e - m) * (e - m) / (n - 1.0);
  s.spread = std::sqrt(s.spread);
  s.mean_error = m - truth;
  for (const double e : se) s.mean_stderr += e / n;
  return s;
}

TEST(AnalysisAccuracy, DISABLED_KdeAgainstLogisticOnQuadronSamples) {
  const QuadronEnsemble ens = QuadronEnsemble::from_packing_limits(73, 0.131, 0.81, 0.855);
  const double beta0 = 5000.0;
  const int trials = 40;
  for (const std::size_t taps : {std::size_t{500}, std::size_t{3000}}) {
    for (const double beta : {4000.0, 6500.0}) {
      std::vector<double> kb, kbs, kz, kzs, lb, lbs, lz, lzs;
      for (int t = 0; t < trials; ++t) {
        auto to_v = [&](std::vector<double> phi) {
          for (double& p : phi) p = ens.grain_area / p;
          return phi;
        };
        const auto ref = to_v(ens.sample_phi(beta0, taps, 1000 + static_cast<std::uint64_t>(t)));
        const auto s = to_v(ens.sample_phi(beta, taps, 5000 + static_cast<std::uint64_t>(t)));
        OverlapOptions o;
        o.bootstrap = 30;
        o.seed = static_cast<std::uint64_t>(t);
        const auto k = kde_overlap(s, ref, o);
        const auto l = logistic_overlap(s, ref, o);
        ASSERT_TRUE(k && l);
        kb.push_back(-k->slope);
        kbs.push_back(k->slope_stderr);
        kz.push_back(-k->intercept);
        kzs.push_back(k->intercept_stderr);
        lb.push_back(-l->slope);
        lbs.push_back(l->slope_stderr);
        lz.push_back(-l->intercept);
        lzs.push_back(l->intercept_stderr);
      }
      const double tb = beta - beta0;
      const double tz = ens.log_partition(beta) - ens.log_partition(beta0);
      const Summary a = summarise(kb, kbs, tb), b = summarise(lb, lbs, tb);
      const Summary c = summarise(kz, kzs, tz), d = summarise(lz, lzs, tz);
      std::printf(
          "n=%zu beta_rel=%+.0f | kde: bias %+.1f (%+.2f%%) spread %.1f mean stderr %.1f | "
          "logistic: bias %+.1f (%+.2f%%) spread %.1f mean stderr %.1f\n",
          taps, tb, a.mean_error, 100 * a.mean_error / tb, a.spread, a.mean_stderr, b.mean_error,
          100 * b.mean_error / tb, b.spread, b.mean_stderr);
      std::printf(
          "n=%zu ln_z_rel=%+.2f | kde: bias %+.2f spread %.2f mean stderr %.2f | logistic: bias "
          "%+.2f spread %.2f mean stderr %.2f\n",
          taps, tz, c.mean_error, c.spread, c.mean_stderr, d.mean_error, d.spread, d.mean_stderr);
    }
  }
}

// The joint (multinomial) logistic fit against the pairwise one on a ladder of four exact
// samples (reference β = 5000 m⁻²), 40 independent ladders per row, 30 shared bootstrap
// replicates each.
TEST(AnalysisAccuracy, DISABLED_JointAgainstPairwiseLogisticOnQuadronLadders) {
  const QuadronEnsemble ens = QuadronEnsemble::from_packing_limits(73, 0.131, 0.81, 0.855);
  const std::vector<double> betas{3500.0, 5000.0, 6500.0, 8000.0};
  const std::size_t ref = 1;
  const int trials = 40;
  for (const std::size_t taps : {std::size_t{500}, std::size_t{3000}}) {
    std::vector<std::vector<double>> jb(betas.size()), jbs(betas.size()), pb(betas.size()),
        pbs(betas.size());
    for (int t = 0; t < trials; ++t) {
      std::vector<std::vector<double>> v(betas.size());
      std::vector<Replicates> reps(betas.size());
      for (std::size_t k = 0; k < betas.size(); ++k) {
        v[k] = ens.sample_phi(betas[k], taps, 100 * static_cast<std::uint64_t>(t) + k);
        for (double& x : v[k]) x = ens.grain_area / x;
        reps[k] = draw_replicates(v[k], bootstrap_block_length(taps, 0.5), 30,
                                  seed_for(static_cast<std::uint64_t>(t), std::to_string(k)));
      }
      const std::vector<std::span<const double>> samples(v.begin(), v.end());
      std::vector<const Replicates*> rp;
      for (const auto& r : reps) rp.push_back(&r);
      const auto joint = multinomial_overlap(samples, ref, rp);
      ASSERT_TRUE(joint);
      for (std::size_t k = 0; k < betas.size(); ++k) {
        if (k == ref) continue;
        const auto p = logistic_overlap(v[k], v[ref], OverlapOptions{}, reps[k], reps[ref]);
        ASSERT_TRUE(p);
        jb[k].push_back(-(*joint)[k].slope);
        jbs[k].push_back((*joint)[k].slope_stderr);
        pb[k].push_back(-p->slope);
        pbs[k].push_back(p->slope_stderr);
      }
    }
    for (std::size_t k = 0; k < betas.size(); ++k) {
      if (k == ref) continue;
      const double tb = betas[k] - betas[ref];
      const Summary a = summarise(jb[k], jbs[k], tb), b = summarise(pb[k], pbs[k], tb);
      std::printf(
          "n=%zu beta_rel=%+.0f | joint: bias %+.1f (%+.2f%%) spread %.1f mean stderr %.1f | "
          "pairwise: bias %+.1f (%+.2f%%) spread %.1f mean stderr %.1f\n",
          taps, tb, a.mean_error, 100 * a.mean_error / tb, a.spread, a.mean_stderr, b.mean_error,
          100 * b.mean_error / tb, b.spread, b.mean_stderr);
    }
  }
}

}  // namespace
}  // namespace edwards::analysis
