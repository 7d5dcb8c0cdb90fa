// Is the bootstrap covariance of the ideal-quadron fit's residuals right? Series drawn from one
// quadron ensemble at the paper study's 19 points (their β, lengths and reference as in
// docs/figures/paper-study/protocol-null.json, data 1e5b717), the joint logistic β_rel with
// bootstrap replicates as `edwards analyze` draws them, and the residuals
// r_i = 1/φ̄_i - model(β_rel,i + β0) at the TRUE N z̄/V_g and β0: their covariance over many
// sets against the mean bootstrap covariance of one set. The GLS fit is right only if the two
// agree (χ² at the truth ≈ points). Then the two-protocol fit's Δ(N z̄/V_g): spread against
// stated error. docs/analysis.md, "The quadron fit's residual covariance".
//
// Also the two-protocol fit's Δ(N z̄/V_g) error from refitting every replicate (the bootstrap
// of the estimator), for the GLS fit and for the diagonal (effective-variance) one.
//
//   quadron_residual_covariance [SETS=40] [MODE]
//   MODE block: the moving-block bootstrap of analyze; circular: the same blocks wrapping around
//   the series' end; iid: blocks of one tap; model: each
//   series redrawn from the joint logistic fit's reweighting of the pooled taps (one density of
//   states in the bootstrap world too); parametric: each series drawn anew from the quadron
//   ensemble at its fitted β_rel + β0 (a continuous density of states, the model's);
//   parametric-truth: the same at the true β (new sets of the data's own world: the right
//   covariance); parametric-scattered: at the true β plus independent normal scatter of each
//   point's Fisher error (the fit's scatter, but not the data's own).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "engine/analysis/block_bootstrap.h"
#include "engine/analysis/ideal_quadron.h"
#include "engine/analysis/multinomial_logistic.h"
#include "engine/analysis/quadron_ensemble.h"

using namespace edwards::analysis;

namespace {
constexpr int kReplicates = 200;
constexpr double kGrainArea = 0.13163294541848522;
constexpr std::size_t kCells = 75;
constexpr std::size_t kReference = 10;  // negative-g-480-a26
constexpr std::size_t kNegative = 12;   // the first 12 points are negative g
const std::vector<double> kBeta = {14229.2, 12113.7, 10822.0, 9628.0,  8865.6, 8781.9, 7927.6,
                                   7810.9,  8264.8,  8193.4,  8150.77, 8475.1, 3535.8, 3341.4,
                                   3939.2,  4132.6,  7029.1,  7014.9,  6783.5};
const std::vector<std::size_t> kTaps = {400, 400, 400, 150, 150, 150, 140, 380, 150, 150,
                                        400, 400, 400, 310, 150, 150, 400, 150, 400};

Eigen::MatrixXd covariance_of_rows(const Eigen::MatrixXd& m) {
  const Eigen::MatrixXd c = m.rowwise() - m.colwise().mean();
  return c.transpose() * c / static_cast<double>(m.rows() - 1);
}

double mean_of(std::span<const double> v) {
  double sum = 0.0;
  for (const double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

double inverse_phi_mean(std::span<const double> v) {
  double sum = 0.0;
  for (const double x : v) sum += kGrainArea / x;
  return static_cast<double>(v.size()) / sum;
}

// Moving blocks that wrap around the series' end (the circular block bootstrap): every tap is
// in as many blocks as every other, where `analyze`'s blocks hold the first and last taps less.
Replicates circular_replicates(std::span<const double> x, std::size_t block, std::size_t count,
                               std::uint64_t seed) {
  BootstrapRng rng(seed);
  const std::size_t n = x.size();
  Replicates out(count);
  for (auto& rep : out) {
    rep.reserve(n + block);
    while (rep.size() < n) {
      const auto start = static_cast<std::size_t>(rng() % n);
      for (std::size_t k = 0; k < block; ++k) rep.push_back(x[(start + k) % n]);
    }
    rep.resize(n);
  }
  return out;
}

// Each series redrawn (with replacement) from the pooled taps weighted by P(series | V) of the
// joint fit: the fit's own estimate of that series' distribution.
void model_replicates(const std::vector<std::vector<double>>& v,
                      const std::vector<std::span<const double>>& samples,
                      std::vector<Replicates>& reps, std::uint64_t seed) {
  const auto q = multinomial_q_lines(samples, kReference);
  std::vector<double> pool;
  for (const auto& x : v) pool.insert(pool.end(), x.begin(), x.end());
  std::mt19937_64 rng(seed);
  const std::size_t n = v.size();
  // P(series k | V_j) for every pooled tap j, row j: softmax of the fit's η_k(V_j).
  std::vector<double> posterior(pool.size() * n);
  for (std::size_t j = 0; j < pool.size(); ++j) {
    double den = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const double eta = k == kReference ? 0.0
                                         : q->intercept[k] +
                                               std::log(static_cast<double>(v[k].size()) /
                                                        static_cast<double>(v[kReference].size())) +
                                               q->slope[k] * pool[j];
      posterior[j * n + k] = std::exp(eta);
      den += posterior[j * n + k];
    }
    for (std::size_t k = 0; k < n; ++k) posterior[j * n + k] /= den;
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> cdf(pool.size());
    double acc = 0.0;
    for (std::size_t j = 0; j < pool.size(); ++j) {
      acc += posterior[j * n + i];
      cdf[j] = acc;
    }
    std::uniform_real_distribution<double> u(0.0, acc);
    for (auto& rep : reps[i]) {
      for (auto& x : rep) x = pool[std::lower_bound(cdf.begin(), cdf.end(), u(rng)) - cdf.begin()];
    }
  }
}
}  // namespace

int main(int argc, char** argv) {
  const int sets = argc > 1 ? std::atoi(argv[1]) : 40;
  const std::string mode = argc > 2 ? argv[2] : "block";
  const PackingLimits limits;
  const auto ensemble =
      QuadronEnsemble::from_packing_limits(kCells, kGrainArea, limits.phi_rlp, limits.phi_rcp);
  const double a = static_cast<double>(kCells) / kGrainArea;
  const double beta0 = kBeta[kReference];
  const auto n = static_cast<Eigen::Index>(kBeta.size());
  Eigen::MatrixXd residuals(sets, n);
  Eigen::MatrixXd boot = Eigen::MatrixXd::Zero(n, n);
  double chi2_truth = 0.0, chi2_stacked = 0.0, chi2_mean_volume = 0.0, chi2_beta_rel_boot = 0.0,
         chi2_beta_rel_fisher = 0.0;
  std::vector<double> da, da_stated, chi2_per_dof, diag_da, diag_da_boot, diag_da_fit, diag_chi2,
      gls_da_boot;
  for (int s = 0; s < sets; ++s) {
    std::vector<std::vector<double>> v(kBeta.size());
    std::vector<Replicates> reps(kBeta.size());
    std::vector<std::span<const double>> samples;
    std::vector<const Replicates*> rp;
    for (std::size_t i = 0; i < kBeta.size(); ++i) {
      for (const double p : ensemble.sample_phi(kBeta[i], kTaps[i], 1000003ULL * s + i + 17)) {
        v[i].push_back(kGrainArea / p);
      }
      const std::size_t block = mode == "iid" ? 1 : bootstrap_block_length(v[i].size(), 0.5);
      const std::uint64_t seed = 99991ULL * s + 7 * i + 3;
      reps[i] = mode == "circular" ? circular_replicates(v[i], block, kReplicates, seed)
                                   : draw_replicates(v[i], block, kReplicates, seed);
    }
    for (std::size_t i = 0; i < kBeta.size(); ++i) {
      samples.emplace_back(v[i]);
      rp.push_back(&reps[i]);
    }
    if (mode == "model") model_replicates(v, samples, reps, 777ULL * s + 5);
    const auto fisher = multinomial_q_lines(samples, kReference);
    if (!fisher) continue;
    if (mode.starts_with("parametric")) {
      for (std::size_t i = 0; i < kBeta.size(); ++i) {
        std::mt19937_64 scatter_rng(31337ULL * s + i);
        std::normal_distribution<double> scatter(0.0, slope_stderr(*fisher, i));
        const double beta = mode == "parametric-truth"       ? kBeta[i]
                            : mode == "parametric-scattered" ? kBeta[i] + scatter(scatter_rng)
                                                             : -fisher->slope[i] + beta0;
        for (int b = 0; b < kReplicates; ++b) {
          auto& rep = reps[i][static_cast<std::size_t>(b)];
          const auto phi = ensemble.sample_phi(beta, kTaps[i], 424242ULL * s + 1009ULL * b + i);
          for (std::size_t t = 0; t < rep.size(); ++t) rep[t] = kGrainArea / phi[t];
        }
      }
    }
    const auto fit = multinomial_overlap(samples, kReference, rp);
    if (!fit) continue;
    {
      // The points' (⟨V⟩/V_g, β_rel) against their true values, with the bootstrap covariance
      // of both; β_rel alone also with the inverse Fisher information (right for these
      // independent taps).
      const Eigen::Index m = n - 1;
      Eigen::VectorXd z(n + m);
      Eigen::MatrixXd zr(kReplicates, n + m), fisher_c(m, m);
      Eigen::Index col = n;
      for (std::size_t k = 0; k < kBeta.size(); ++k) {
        const auto i = static_cast<Eigen::Index>(k);
        z(i) = mean_of(v[k]) / kGrainArea - ensemble.mean_volume(kBeta[k]) / kGrainArea;
        for (int b = 0; b < kReplicates; ++b) zr(b, i) = mean_of(reps[k][b]) / kGrainArea;
        if (k == kReference) continue;
        z(col) = -(*fit)[k].slope - (kBeta[k] - kBeta[kReference]);
        for (int b = 0; b < kReplicates; ++b) zr(b, col) = -(*fit)[k].slope_replicates[b];
        Eigen::Index row = 0;
        for (std::size_t l = 0; l < kBeta.size(); ++l) {
          if (l == kReference) continue;
          fisher_c(col - n, row++) = fisher->slope_covariance[k * kBeta.size() + l];
        }
        ++col;
      }
      const Eigen::MatrixXd cz = covariance_of_rows(zr);
      const Eigen::VectorXd x = z.tail(m), y = z.head(n);
      chi2_stacked += z.dot(cz.llt().solve(z));
      chi2_mean_volume += y.dot(cz.topLeftCorner(n, n).llt().solve(y));
      chi2_beta_rel_boot += x.dot(cz.bottomRightCorner(m, m).llt().solve(x));
      chi2_beta_rel_fisher += x.dot(fisher_c.llt().solve(x));
    }
    std::vector<QuadronPoint> points(kBeta.size());
    Eigen::MatrixXd rb(kReplicates, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      QuadronPoint& q = points[k];
      q.beta_rel = -(*fit)[k].slope;
      q.inverse_phi = inverse_phi_mean(v[k]);
      q.beta_rel_stderr = k == kReference ? 0.0 : (*fit)[k].slope_stderr;
      residuals(s, i) = q.inverse_phi - quadron_inverse_phi(q.beta_rel + beta0, a, limits);
      for (int b = 0; b < kReplicates; ++b) {
        const double x = k == kReference ? 0.0 : -(*fit)[k].slope_replicates[b];
        const double y = inverse_phi_mean(reps[k][b]);
        q.beta_rel_replicates.push_back(x);
        q.inverse_phi_replicates.push_back(y);
        rb(b, i) = y - quadron_inverse_phi(x + beta0, a, limits);
      }
    }
    const Eigen::MatrixXd c = covariance_of_rows(rb);
    boot += c;
    const Eigen::VectorXd r = residuals.row(s).transpose();
    chi2_truth += r.dot(c.llt().solve(r));
    std::vector<std::size_t> group(kBeta.size());
    for (std::size_t i = 0; i < group.size(); ++i) group[i] = i < kNegative ? 0 : 1;
    std::string error;
    const auto g = fit_ideal_quadron_groups(points, group, {a, a}, {beta0, beta0}, limits, &error);
    // The bootstrap of an estimator: the two-protocol fit of `base` (its weights, its replicate
    // arrays) refitted with every replicate's values; the spread of its Δ(N z̄/V_g).
    const auto refit_spread = [&](const std::vector<QuadronPoint>& base,
                                  const GroupedQuadronFit& f) {
      std::vector<double> reps_da;
      for (int b = 0; b < kReplicates; ++b) {
        std::vector<QuadronPoint> rq = base;
        for (std::size_t k = 0; k < rq.size(); ++k) {
          rq[k].beta_rel = points[k].beta_rel_replicates[static_cast<std::size_t>(b)];
          rq[k].inverse_phi = points[k].inverse_phi_replicates[static_cast<std::size_t>(b)];
        }
        std::string e;
        const auto rf = fit_ideal_quadron_groups(rq, group, f.nz_over_vg, f.beta0, limits, &e);
        if (rf) reps_da.push_back(rf->nz_over_vg[0] - rf->nz_over_vg[1]);
      }
      return replicate_std(reps_da);
    };
    {
      // The diagonal (effective-variance) two-protocol fit: without replicates in its points.
      std::vector<QuadronPoint> diag = points;
      for (auto& q : diag) {
        q.inverse_phi_stderr = replicate_std(q.inverse_phi_replicates);
        q.beta_rel_replicates.clear();
        q.inverse_phi_replicates.clear();
      }
      std::string e;
      const auto d = fit_ideal_quadron_groups(diag, group, {a, a}, {beta0, beta0}, limits, &e);
      if (d) {
        diag_da.push_back(d->nz_over_vg[0] - d->nz_over_vg[1]);
        diag_da_boot.push_back(refit_spread(diag, *d));
        diag_da_fit.push_back(
            std::sqrt(d->covariance[0] + d->covariance[2 * 4 + 2] - 2.0 * d->covariance[2]));
        diag_chi2.push_back(d->chi2 / d->dof);
      }
    }
    if (g) {
      // The GLS fit refitted keeps the replicate arrays, so the same covariance C.
      gls_da_boot.push_back(refit_spread(points, *g));
      da.push_back(g->nz_over_vg[0] - g->nz_over_vg[1]);
      da_stated.push_back(
          std::sqrt(g->covariance[0] + g->covariance[2 * 4 + 2] - 2.0 * g->covariance[2]));
      chi2_per_dof.push_back(g->chi2 / g->dof);
    }
  }
  boot /= sets;
  const Eigen::MatrixXd empirical = covariance_of_rows(residuals);
  const Eigen::MatrixXd l_inv = boot.llt().matrixL().solve(Eigen::MatrixXd::Identity(n, n));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> whitened(l_inv * empirical *
                                                                l_inv.transpose());
  const auto mean_sd = [](const std::vector<double>& x, double* sd) {
    double m = 0.0, m2 = 0.0;
    for (const double e : x) m += e;
    m /= static_cast<double>(x.size());
    for (const double e : x) m2 += (e - m) * (e - m);
    *sd = std::sqrt(m2 / static_cast<double>(x.size() - 1));
    return m;
  };
  std::printf("%d sets, bootstrap %s, %d replicates, %lld points\n", sets, mode.c_str(),
              kReplicates, static_cast<long long>(n));
  std::printf(
      "chi2 of the residuals at the truth, bootstrap covariance: mean %.2f "
      "(right covariance: %.1f)\n",
      chi2_truth / sets,
      static_cast<double>(n) * (kReplicates - 1) / (kReplicates - static_cast<double>(n) - 2.0));
  std::printf("sd of r_i, over the sets / bootstrap:");
  for (Eigen::Index i = 0; i < n; ++i) {
    std::printf(" %.2f", std::sqrt(empirical(i, i) / boot(i, i)));
  }
  std::printf(
      "\neigenvalues of the empirical covariance whitened by the bootstrap's "
      "(1 where they agree):");
  for (Eigen::Index i = 0; i < n; ++i) std::printf(" %.2f", whitened.eigenvalues()(i));
  double sd = 0.0, stated_sd = 0.0, chi_sd = 0.0;
  const double m = mean_sd(da, &sd);
  const double stated = mean_sd(da_stated, &stated_sd);
  const double chi = mean_sd(chi2_per_dof, &chi_sd);
  std::printf(
      "\ntwo-protocol GLS fit: chi2/dof mean %.2f; d(N z/V_g) mean %.2f, spread %.2f, "
      "stated error mean %.2f (spread/stated %.2f)\n",
      chi, m, sd, stated, sd / stated);
  {
    double s0 = 0.0;
    const double gb = mean_sd(gls_da_boot, &s0);
    std::printf(
        "two-protocol GLS fit, its bootstrap (refits of the replicates): %.2f "
        "(spread/bootstrap %.2f)\n",
        gb, sd / gb);
  }
  {
    double s1 = 0.0, s2 = 0.0, s3 = 0.0, s4 = 0.0;
    const double dm = mean_sd(diag_da, &s1);
    const double boot_err = mean_sd(diag_da_boot, &s2);
    const double fit_err = mean_sd(diag_da_fit, &s3);
    const double dchi = mean_sd(diag_chi2, &s4);
    std::printf(
        "two-protocol diagonal fit (%zu sets): chi2/dof mean %.2f; d(N z/V_g) mean %.2f, spread "
        "%.2f; its bootstrap (refits of the replicates) %.2f (spread/bootstrap %.2f), the fit's "
        "own error %.2f (spread/fit %.2f)\n",
        diag_da.size(), dchi, dm, s1, boot_err, s1 / boot_err, fit_err, s1 / fit_err);
  }
  // Hotelling: with C from R replicates, E[χ²] = p (R - 1)/(R - p - 2) for p components.
  const auto right = [](Eigen::Index p) {
    return static_cast<double>(p) * (kReplicates - 1) /
           (kReplicates - static_cast<double>(p) - 2.0);
  };
  std::printf(
      "the same at the truth, before the residual is formed: (<V>/V_g, beta_rel) %.2f "
      "(right: %.1f); <V>/V_g alone %.2f (%.1f); beta_rel alone %.2f, with the inverse "
      "Fisher information instead %.2f (%.1f)\n",
      chi2_stacked / sets, right(2 * n - 1), chi2_mean_volume / sets, right(n),
      chi2_beta_rel_boot / sets, chi2_beta_rel_fisher / sets, right(n - 1));
  return 0;
}
