#include "engine/analysis/multinomial_logistic.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "engine/analysis/block_bootstrap.h"

namespace edwards::analysis {

namespace {

// Log-likelihood, gradient and negative Hessian at θ = (a_k, b_k) over the non-reference
// classes (index j = position among them), for standardised u.
struct Objective {
  double log_likelihood = 0.0;
  Eigen::VectorXd gradient;
  Eigen::MatrixXd hessian;
};

Objective evaluate(const std::vector<std::vector<double>>& u,
                   const std::vector<Eigen::Index>& column, const Eigen::VectorXd& theta,
                   bool derivatives) {
  const auto m = static_cast<Eigen::Index>(theta.size() / 2);
  Objective o;
  if (derivatives) {
    o.gradient = Eigen::VectorXd::Zero(theta.size());
    o.hessian = Eigen::MatrixXd::Zero(theta.size(), theta.size());
  }
  Eigen::VectorXd eta(m), p(m);
  for (std::size_t k = 0; k < u.size(); ++k) {
    const Eigen::Index own = column[k];  // -1 for the reference
    for (const double x : u[k]) {
      for (Eigen::Index j = 0; j < m; ++j) eta(j) = theta(2 * j) + theta(2 * j + 1) * x;
      // log Σ exp with the reference's 0 included, stable for large η.
      const double top = std::max(0.0, eta.maxCoeff());
      const double denom = std::exp(-top) + (eta.array() - top).exp().sum();
      const double log_denom = top + std::log(denom);
      o.log_likelihood += (own >= 0 ? eta(own) : 0.0) - log_denom;
      if (!derivatives) continue;
      p = (eta.array() - log_denom).exp();
      for (Eigen::Index j = 0; j < m; ++j) {
        const double r = (j == own ? 1.0 : 0.0) - p(j);
        o.gradient(2 * j) += r;
        o.gradient(2 * j + 1) += r * x;
        for (Eigen::Index l = 0; l <= j; ++l) {
          const double w = (j == l ? p(j) : 0.0) - p(j) * p(l);
          o.hessian(2 * j, 2 * l) += w;
          o.hessian(2 * j + 1, 2 * l) += w * x;
          o.hessian(2 * j, 2 * l + 1) += w * x;
          o.hessian(2 * j + 1, 2 * l + 1) += w * x * x;
        }
      }
    }
  }
  if (derivatives) o.hessian = o.hessian.selfadjointView<Eigen::Lower>();
  return o;
}

}  // namespace

std::optional<MultinomialFit> multinomial_q_lines(
    const std::vector<std::span<const double>>& samples, std::size_t reference,
    const MultinomialFit* start) {
  const std::size_t k_count = samples.size();
  if (k_count < 2 || reference >= k_count) return std::nullopt;
  double sum = 0.0, sum2 = 0.0, total = 0.0;
  for (const auto& s : samples) {
    if (s.size() < 2) return std::nullopt;
    for (const double v : s) sum += v;
    total += static_cast<double>(s.size());
  }
  const double mean_v = sum / total;
  for (const auto& s : samples) {
    for (const double v : s) sum2 += (v - mean_v) * (v - mean_v);
  }
  const double sd = std::sqrt(sum2 / (total - 1.0));
  if (!(sd > 0.0)) return std::nullopt;
  std::vector<std::vector<double>> u(k_count);
  std::vector<Eigen::Index> column(k_count, -1);
  Eigen::Index next = 0;
  for (std::size_t k = 0; k < k_count; ++k) {
    u[k].reserve(samples[k].size());
    for (const double v : samples[k]) u[k].push_back((v - mean_v) / sd);
    if (k != reference) column[k] = next++;
  }
  const double n_ref = static_cast<double>(samples[reference].size());
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(2 * next);
  for (std::size_t k = 0; k < k_count; ++k) {
    if (k == reference) continue;
    const double log_ratio = std::log(static_cast<double>(samples[k].size()) / n_ref);
    theta(2 * column[k]) = log_ratio;
    if (start && start->slope.size() == k_count) {
      // η = a + b u with u = (V - mean)/sd equals intercept + ln(n_k/n_r) + slope V.
      theta(2 * column[k]) = start->intercept[k] + log_ratio + start->slope[k] * mean_v;
      theta(2 * column[k] + 1) = start->slope[k] * sd;
    }
  }
  Objective o = evaluate(u, column, theta, true);
  bool converged = false;
  for (int iter = 0; iter < 100 && !converged; ++iter) {
    const Eigen::VectorXd step = o.hessian.ldlt().solve(o.gradient);
    if (!step.allFinite()) return std::nullopt;
    double scale = 1.0;
    Eigen::VectorXd trial = theta + step;
    // Newton on a concave likelihood rarely overshoots; halve when it does.
    for (int h = 0; h < 30; ++h) {
      if (evaluate(u, column, trial, false).log_likelihood >= o.log_likelihood - 1e-9) break;
      scale *= 0.5;
      trial = theta + scale * step;
    }
    converged = (scale * step).norm() < 1e-10 * (1.0 + theta.norm());
    theta = trial;
    // Separation drives a slope to infinity; > 50 per standard deviation of V means a
    // series barely overlaps the others.
    for (Eigen::Index j = 0; j < next; ++j) {
      if (std::abs(theta(2 * j + 1)) > 50.0) return std::nullopt;
    }
    o = evaluate(u, column, theta, true);
  }
  if (!converged) return std::nullopt;
  const Eigen::MatrixXd cov = o.hessian.inverse();
  if (!cov.allFinite()) return std::nullopt;
  MultinomialFit fit;
  fit.slope.assign(k_count, 0.0);
  fit.intercept.assign(k_count, 0.0);
  fit.intercept_stderr.assign(k_count, 0.0);
  const double c = mean_v / sd;
  for (std::size_t k = 0; k < k_count; ++k) {
    if (k == reference) continue;
    const Eigen::Index a = 2 * column[k], b = a + 1;
    fit.slope[k] = theta(b) / sd;
    fit.intercept[k] =
        theta(a) - theta(b) * c - std::log(static_cast<double>(samples[k].size()) / n_ref);
    fit.intercept_stderr[k] = std::sqrt(cov(a, a) - 2.0 * c * cov(a, b) + c * c * cov(b, b));
  }
  fit.slope_covariance.assign(k_count * k_count, 0.0);
  for (std::size_t k = 0; k < k_count; ++k) {
    for (std::size_t l = 0; l < k_count; ++l) {
      if (k == reference || l == reference) continue;
      fit.slope_covariance[k * k_count + l] = cov(2 * column[k] + 1, 2 * column[l] + 1) / (sd * sd);
    }
  }
  return fit;
}

double slope_stderr(const MultinomialFit& fit, std::size_t k) {
  return std::sqrt(fit.slope_covariance[k * fit.slope.size() + k]);
}

std::optional<std::vector<OverlapEstimate>> multinomial_overlap(
    const std::vector<std::span<const double>>& samples, std::size_t reference,
    const std::vector<const Replicates*>& replicates) {
  const auto fit = multinomial_q_lines(samples, reference);
  if (!fit) return std::nullopt;
  std::size_t pooled = 0;
  for (const auto& s : samples) pooled += s.size();
  std::size_t count = std::numeric_limits<std::size_t>::max();
  for (const Replicates* r : replicates) count = std::min(count, r ? r->size() : 0);
  if (replicates.size() != samples.size()) count = 0;
  std::vector<OverlapEstimate> out(samples.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < samples.size(); ++k) {
    out[k].method = "logistic";
    out[k].slope = fit->slope[k];
    out[k].intercept = fit->intercept[k];
    out[k].slope_stderr_fisher = slope_stderr(*fit, k);
    out[k].points = pooled;
    out[k].slope_replicates.assign(count, nan);
    out[k].intercept_replicates.assign(count, nan);
  }
  std::size_t failed = 0;
  std::vector<std::span<const double>> rep(samples.size());
  for (std::size_t b = 0; b < count; ++b) {
    for (std::size_t k = 0; k < samples.size(); ++k) rep[k] = (*replicates[k])[b];
    const auto r = multinomial_q_lines(rep, reference, &*fit);
    if (!r) {
      ++failed;
      continue;
    }
    for (std::size_t k = 0; k < samples.size(); ++k) {
      out[k].slope_replicates[b] = r->slope[k];
      out[k].intercept_replicates[b] = r->intercept[k];
    }
  }
  for (auto& e : out) {
    e.bootstrap_replicates = count - failed;
    e.bootstrap_failed = failed;
    e.slope_stderr = replicate_std(e.slope_replicates);
    e.intercept_stderr = replicate_std(e.intercept_replicates);
    if (failed > 0) {
      std::ostringstream msg;
      msg << "bootstrap: " << failed << " of " << count
          << " replicates of the joint fit did not converge (separation) and were skipped";
      e.warnings.push_back(msg.str());
    }
  }
  return out;
}

}  // namespace edwards::analysis
