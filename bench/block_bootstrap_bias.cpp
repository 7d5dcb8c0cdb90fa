// Is the moving-block bootstrap's error of a mean right at the study's series lengths? The
// bootstrap variance of the mean (replicates as `edwards analyze` draws them, block length from
// its rule with the true τ_int) against the exact variance, for
//  - independent taps from the ideal-quadron ensemble at the 19 points of
//    bench/quadron_residual_covariance (their β, lengths): the bootstrap variance over the exact
//    one, the χ² of the 19 means at the truth with the bootstrap variances (19 if right) and
//    with the bootstrap covariance (Hotelling's 19 (R-1)/(R-21) if right), for blocks of one tap
//    too;
//  - Gaussian AR(1) series of τ_int 0.5 ... 3 (ρ = (2τ-1)/(2τ+1)) and 150 ... 3000 taps: the
//    bootstrap variance over the exact Var(x̄) = γ0/n [1 + 2 Σ (1-k/n) ρ^k], and the bias the
//    Bartlett window of blocks of L predicts for long series, -2ρ/(L (1-ρ²)).
// RULE, for the AR(1) series only: "rule" (analyze's block length, the default), "scaled"
// (⌈n^(1/3)⌉ · max(1, 2τ_int)) or "politis-white" (the MSE-optimal length for AR(1),
// (3/2)^(1/3) ((4τ² − 1)/(4τ))^(2/3) n^(1/3), at least ⌈n^(1/3)⌉): longer blocks tried against
// the bias. docs/analysis.md, "The moving-block bootstrap's own bias".
//
//   block_bootstrap_bias [SETS=600] [AR_SETS=400] [RULE=rule]
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "engine/analysis/block_bootstrap.h"
#include "engine/analysis/ideal_quadron.h"
#include "engine/analysis/quadron_ensemble.h"

using namespace edwards::analysis;

namespace {
constexpr std::size_t kReplicates = 200;  // analyze's default
constexpr double kGrainArea = 0.13163294541848522;
const std::vector<double> kBeta = {14229.2, 12113.7, 10822.0, 9628.0,  8865.6, 8781.9, 7927.6,
                                   7810.9,  8264.8,  8193.4,  8150.77, 8475.1, 3535.8, 3341.4,
                                   3939.2,  4132.6,  7029.1,  7014.9,  6783.5};
const std::vector<std::size_t> kTaps = {400, 400, 400, 150, 150, 150, 140, 380, 150, 150,
                                        400, 400, 400, 310, 150, 150, 400, 150, 400};

double mean_of(std::span<const double> v) {
  double s = 0.0;
  for (const double x : v) s += x;
  return s / static_cast<double>(v.size());
}

std::vector<double> replicate_means(const Replicates& reps) {
  std::vector<double> m;
  m.reserve(reps.size());
  for (const auto& r : reps) m.push_back(mean_of(r));
  return m;
}

void quadron_sets(int sets, bool blocks) {
  const PackingLimits limits;
  const auto ensemble =
      QuadronEnsemble::from_packing_limits(75, kGrainArea, limits.phi_rlp, limits.phi_rcp);
  const auto n = static_cast<Eigen::Index>(kBeta.size());
  double ratio = 0.0, diagonal = 0.0, full = 0.0;
  for (int s = 0; s < sets; ++s) {
    Eigen::MatrixXd zr(kReplicates, n);
    Eigen::VectorXd z(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      std::vector<double> v;
      // The seeds of quadron_residual_covariance: its first sets are these.
      for (const double p : ensemble.sample_phi(kBeta[k], kTaps[k], 1000003ULL * s + k + 17)) {
        v.push_back(kGrainArea / p);
      }
      const std::size_t block = blocks ? bootstrap_block_length(v.size(), 0.5) : 1;
      const auto means =
          replicate_means(draw_replicates(v, block, kReplicates, 99991ULL * s + 7 * k + 3));
      for (std::size_t b = 0; b < kReplicates; ++b) zr(static_cast<Eigen::Index>(b), i) = means[b];
      const double var = std::pow(replicate_std(means), 2);
      z(i) = mean_of(v) - ensemble.mean_volume(kBeta[k]);
      ratio += var / (ensemble.volume_variance(kBeta[k]) / static_cast<double>(v.size()));
      diagonal += z(i) * z(i) / var;
    }
    const Eigen::MatrixXd c0 = zr.rowwise() - zr.colwise().mean();
    const Eigen::MatrixXd c = c0.transpose() * c0 / static_cast<double>(kReplicates - 1);
    full += z.dot(c.llt().solve(z));
  }
  const double hotelling = static_cast<double>(n) * (kReplicates - 1.0) /
                           (static_cast<double>(kReplicates) - static_cast<double>(n) - 2.0);
  std::printf("quadron, %s, %d sets: Var*/Var %.4f; chi2 diagonal %.2f (19), full %.2f (%.2f)\n",
              blocks ? "moving blocks" : "blocks of one", sets,
              ratio / (sets * static_cast<double>(n)), diagonal / sets, full / sets, hotelling);
}

std::size_t block_length(const std::string& rule, std::size_t taps, double tau) {
  const double by_n = std::ceil(std::cbrt(static_cast<double>(taps)));
  double l = static_cast<double>(bootstrap_block_length(taps, tau));
  if (rule == "scaled") l = std::ceil(by_n * std::max(1.0, 2.0 * tau));
  if (rule == "politis-white") {
    const double g = (4.0 * tau * tau - 1.0) / (4.0 * tau);  // Σ|k|ρ^k / Σρ^|k|, AR(1)
    l = std::max(by_n, std::ceil(std::cbrt(1.5) * std::pow(g, 2.0 / 3.0) *
                                 std::cbrt(static_cast<double>(taps))));
  }
  return std::min(taps, static_cast<std::size_t>(l));
}

void ar1(int sets, double tau, std::size_t taps, const std::string& rule) {
  const double rho = (2.0 * tau - 1.0) / (2.0 * tau + 1.0);
  const double nd = static_cast<double>(taps);
  double sum = 1.0;
  double rk = 1.0;
  for (std::size_t k = 1; k < taps; ++k) {
    rk *= rho;
    sum += 2.0 * (1.0 - static_cast<double>(k) / nd) * rk;
  }
  const double exact = sum / nd;  // γ0 = 1
  const std::size_t block = block_length(rule, taps, tau);
  std::mt19937_64 rng(12345ULL + static_cast<std::uint64_t>(tau * 1000) * 7919ULL + taps);
  std::normal_distribution<double> normal(0.0, 1.0);
  double ratio = 0.0, chi2 = 0.0;
  std::vector<double> x(taps);
  for (int s = 0; s < sets; ++s) {
    x[0] = normal(rng);
    for (std::size_t t = 1; t < taps; ++t) {
      x[t] = rho * x[t - 1] + std::sqrt(1 - rho * rho) * normal(rng);
    }
    const double var = std::pow(
        replicate_std(replicate_means(draw_replicates(x, block, kReplicates, 777ULL * s + 1))), 2);
    ratio += var / exact;
    const double m = mean_of(x);
    chi2 += m * m / var;
  }
  std::printf(
      "AR(1) tau_int %.2f, %4zu taps, L %3zu: Var*/Var %.3f (Bartlett, long series: %.3f); "
      "mean z^2 %.3f (1)\n",
      tau, taps, block, ratio / sets,
      1.0 - 2.0 * rho / (static_cast<double>(block) * (1.0 - rho * rho)), chi2 / sets);
}
}  // namespace

int main(int argc, char** argv) {
  const int sets = argc > 1 ? std::atoi(argv[1]) : 600;
  const int ar_sets = argc > 2 ? std::atoi(argv[2]) : 400;
  const std::string rule = argc > 3 ? argv[3] : "rule";
  if (rule != "rule" && rule != "scaled" && rule != "politis-white") {
    std::fprintf(stderr, "RULE: rule, scaled or politis-white, not '%s'\n", rule.c_str());
    return 2;
  }
  if (rule == "rule") {
    quadron_sets(sets, true);
    quadron_sets(sets, false);
  }
  for (const double tau : {0.5, 1.0, 1.5, 3.0}) {
    for (const std::size_t taps : {150, 400, 1000, 3000}) ar1(ar_sets, tau, taps, rule);
  }
  return 0;
}
