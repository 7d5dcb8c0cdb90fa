#include "engine/analysis/logistic.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "engine/analysis/block_bootstrap.h"
#include "engine/analysis/stats.h"

namespace edwards::analysis {

std::optional<LogisticFit> logistic_q_line(std::span<const double> series_v,
                                           std::span<const double> reference_v) {
  const std::size_t n1 = series_v.size(), n0 = reference_v.size();
  if (n1 < 2 || n0 < 2) return std::nullopt;
  std::vector<double> v(series_v.begin(), series_v.end());
  v.insert(v.end(), reference_v.begin(), reference_v.end());
  const double m = mean(v);
  const double s = standard_deviation(v);
  if (!(s > 0.0)) return std::nullopt;
  std::vector<double> u(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) u[i] = (v[i] - m) / s;

  Eigen::Vector2d theta(std::log(static_cast<double>(n1) / static_cast<double>(n0)), 0.0);
  Eigen::Matrix2d hessian = Eigen::Matrix2d::Zero();
  bool converged = false;
  for (int iter = 0; iter < 100 && !converged; ++iter) {
    Eigen::Vector2d gradient = Eigen::Vector2d::Zero();
    hessian.setZero();
    for (std::size_t i = 0; i < u.size(); ++i) {
      const double y = i < n1 ? 1.0 : 0.0;
      const double p = 1.0 / (1.0 + std::exp(-(theta(0) + theta(1) * u[i])));
      const double w = p * (1.0 - p);
      gradient += (y - p) * Eigen::Vector2d(1.0, u[i]);
      hessian += w * Eigen::Vector2d(1.0, u[i]) * Eigen::RowVector2d(1.0, u[i]);
    }
    const Eigen::Vector2d step = hessian.ldlt().solve(gradient);
    if (!step.allFinite()) return std::nullopt;
    theta += step;
    converged = step.norm() < 1e-10 * (1.0 + theta.norm());
    // Separation drives the slope to infinity; |slope| > 50 per standard deviation of V
    // means the two samples barely overlap.
    if (std::abs(theta(1)) > 50.0) return std::nullopt;
  }
  if (!converged) return std::nullopt;
  const Eigen::Matrix2d cov = hessian.inverse();
  LogisticFit fit;
  fit.slope = theta(1) / s;
  fit.intercept =
      theta(0) - theta(1) * m / s - std::log(static_cast<double>(n1) / static_cast<double>(n0));
  fit.slope_stderr = std::sqrt(cov(1, 1)) / s;
  // intercept = θ0 - (m/s) θ1: var = c00 - 2 (m/s) c01 + (m/s)² c11.
  const double k = m / s;
  fit.intercept_stderr = std::sqrt(cov(0, 0) - 2.0 * k * cov(0, 1) + k * k * cov(1, 1));
  return fit;
}

std::optional<OverlapEstimate> logistic_overlap(std::span<const double> series_v,
                                                std::span<const double> reference_v,
                                                const OverlapOptions& options) {
  const auto [s, r] = draw_pair_replicates(series_v, reference_v, options);
  return logistic_overlap(series_v, reference_v, options, s, r);
}

std::optional<OverlapEstimate> logistic_overlap(std::span<const double> series_v,
                                                std::span<const double> reference_v,
                                                const OverlapOptions& options,
                                                const Replicates& series_replicates,
                                                const Replicates& reference_replicates) {
  const auto kde = kde_overlap_point(series_v, reference_v, options.kernel, options.points);
  if (!kde) return std::nullopt;
  const auto fit = logistic_q_line(series_v, reference_v);
  if (!fit) return std::nullopt;
  OverlapEstimate e;
  e.method = "logistic";
  e.slope = fit->slope;
  e.intercept = fit->intercept;
  e.slope_stderr_fisher = fit->slope_stderr;
  e.v_range = kde->range;
  e.points = series_v.size() + reference_v.size();
  const std::size_t count = std::min(series_replicates.size(), reference_replicates.size());
  e.slope_replicates.assign(count, std::numeric_limits<double>::quiet_NaN());
  e.intercept_replicates = e.slope_replicates;
  for (std::size_t b = 0; b < count; ++b) {
    const auto rep = logistic_q_line(series_replicates[b], reference_replicates[b]);
    if (!rep) {
      ++e.bootstrap_failed;
      continue;
    }
    e.slope_replicates[b] = rep->slope;
    e.intercept_replicates[b] = rep->intercept;
  }
  e.bootstrap_replicates = count - e.bootstrap_failed;
  e.slope_stderr = replicate_std(e.slope_replicates);
  e.intercept_stderr = replicate_std(e.intercept_replicates);
  if (e.bootstrap_failed > 0) {
    std::ostringstream msg;
    msg << "bootstrap: " << e.bootstrap_failed << " of " << count
        << " replicates were separable and were skipped";
    e.warnings.push_back(msg.str());
  }
  return e;
}

}  // namespace edwards::analysis
