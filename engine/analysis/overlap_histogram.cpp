#include "engine/analysis/overlap_histogram.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "engine/analysis/block_bootstrap.h"

namespace edwards::analysis {

namespace {
// Where the segment from (x0, y0) to (x1, y1) crosses y = level.
double crossing(double x0, double y0, double x1, double y1, double level) {
  if (y1 == y0) return 0.5 * (x0 + x1);
  return x0 + (level - y0) * (x1 - x0) / (y1 - y0);
}
}  // namespace

Range superlevel_range(const KernelDensity& density, double level) {
  const double h = density.bandwidth();
  const std::vector<double> xs = linspace(density.min() - 3.0 * h, density.max() + 3.0 * h, 128);
  const std::vector<double> ps = density.evaluate(xs);
  const double threshold = level * *std::max_element(ps.begin(), ps.end());
  std::size_t first = 0;
  while (first < ps.size() && !(ps[first] > threshold)) ++first;
  std::size_t last = ps.size() - 1;
  while (last > first && !(ps[last] > threshold)) --last;
  Range r{xs[first], xs[last]};
  if (first > 0) r.lo = crossing(xs[first - 1], ps[first - 1], xs[first], ps[first], threshold);
  if (last + 1 < ps.size()) {
    r.hi = crossing(xs[last], ps[last], xs[last + 1], ps[last + 1], threshold);
  }
  return r;
}

Range overlap_range(const KernelDensity& a, const KernelDensity& b, double level) {
  const Range ra = superlevel_range(a, level);
  const Range rb = superlevel_range(b, level);
  return {std::max(ra.lo, rb.lo), std::min(ra.hi, rb.hi)};
}

std::size_t count_inside(std::span<const double> x, Range range) {
  return static_cast<std::size_t>(
      std::count_if(x.begin(), x.end(), [&](double v) { return v >= range.lo && v <= range.hi; }));
}

QCurve q_curve(const KernelDensity& series, const KernelDensity& reference, Range range,
               std::size_t points) {
  QCurve c;
  c.v = linspace(range.lo, range.hi, points);
  c.q.resize(points);
  for (std::size_t i = 0; i < points; ++i) c.q[i] = std::log(series(c.v[i]) / reference(c.v[i]));
  return c;
}

LineFit fit_q_line(const QCurve& curve) {
  const auto n = static_cast<Eigen::Index>(curve.v.size());
  const double v_mid = 0.5 * (curve.v.front() + curve.v.back());
  const double v_scale = std::max(0.5 * (curve.v.back() - curve.v.front()), 1e-300);
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = (curve.v[static_cast<std::size_t>(i)] - v_mid) / v_scale;
    a(i, 0) = 1.0;
    a(i, 1) = u;
    a(i, 2) = u * u;
    y(i) = curve.q[static_cast<std::size_t>(i)];
  }
  const Eigen::VectorXd line = a.leftCols(2).colPivHouseholderQr().solve(y);
  const Eigen::VectorXd parabola = a.colPivHouseholderQr().solve(y);
  LineFit fit;
  fit.slope = line(1) / v_scale;
  fit.intercept = line(0) - fit.slope * v_mid;
  fit.curvature = parabola(2) / (v_scale * v_scale);
  const Eigen::VectorXd residual = y - a.leftCols(2) * line;
  const double ss_tot = (y.array() - y.mean()).square().sum();
  fit.r2 = ss_tot > 0.0 ? 1.0 - residual.squaredNorm() / ss_tot : 1.0;
  return fit;
}

std::optional<KdeOverlapPoint> kde_overlap_point(std::span<const double> series_v,
                                                 std::span<const double> reference_v, Kernel kernel,
                                                 std::size_t points) {
  const KernelDensity series(series_v, kernel, silverman_bandwidth(series_v));
  const KernelDensity reference(reference_v, kernel, silverman_bandwidth(reference_v));
  const Range range = overlap_range(series, reference);
  if (range.empty() || count_inside(series_v, range) < kMinTapsInOverlap ||
      count_inside(reference_v, range) < kMinTapsInOverlap) {
    return std::nullopt;
  }
  KdeOverlapPoint p;
  p.range = range;
  p.curve = q_curve(series, reference, range, points);
  for (const double q : p.curve.q) {
    if (!std::isfinite(q)) return std::nullopt;  // a density vanished inside the range
  }
  p.fit = fit_q_line(p.curve);
  return p;
}

std::pair<Replicates, Replicates> draw_pair_replicates(std::span<const double> series_v,
                                                       std::span<const double> reference_v,
                                                       const OverlapOptions& options) {
  BootstrapRng rng(options.seed);
  std::pair<Replicates, Replicates> out;
  for (std::size_t b = 0; b < options.bootstrap; ++b) {
    out.first.push_back(block_resample(series_v, options.block_length_series, rng));
    out.second.push_back(block_resample(reference_v, options.block_length_reference, rng));
  }
  return out;
}

std::optional<OverlapEstimate> kde_overlap(std::span<const double> series_v,
                                           std::span<const double> reference_v,
                                           const OverlapOptions& options) {
  const auto [s, r] = draw_pair_replicates(series_v, reference_v, options);
  return kde_overlap(series_v, reference_v, options, s, r);
}

std::optional<OverlapEstimate> kde_overlap(std::span<const double> series_v,
                                           std::span<const double> reference_v,
                                           const OverlapOptions& options,
                                           const Replicates& series_replicates,
                                           const Replicates& reference_replicates) {
  const auto point = kde_overlap_point(series_v, reference_v, options.kernel, options.points);
  if (!point) return std::nullopt;
  OverlapEstimate e;
  e.method = "kde";
  e.slope = point->fit.slope;
  e.intercept = point->fit.intercept;
  e.r2 = point->fit.r2;
  e.v_range = point->range;
  e.points = options.points;
  e.curvature = point->fit.curvature;

  const std::size_t count = std::min(series_replicates.size(), reference_replicates.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  e.slope_replicates.assign(count, nan);
  e.intercept_replicates.assign(count, nan);
  std::vector<double> curvatures;
  for (std::size_t b = 0; b < count; ++b) {
    const auto rep = kde_overlap_point(series_replicates[b], reference_replicates[b],
                                       options.kernel, options.points);
    if (!rep) {
      ++e.bootstrap_failed;
      continue;
    }
    e.slope_replicates[b] = rep->fit.slope;
    e.intercept_replicates[b] = rep->fit.intercept;
    curvatures.push_back(rep->fit.curvature);
  }
  e.bootstrap_replicates = curvatures.size();
  e.slope_stderr = replicate_std(e.slope_replicates);
  e.intercept_stderr = replicate_std(e.intercept_replicates);
  e.curvature_stderr = replicate_std(curvatures);
  if (std::isfinite(*e.curvature_stderr) && *e.curvature_stderr > 0.0) {
    const double z = *e.curvature / *e.curvature_stderr;
    if (std::abs(z) > options.curvature_z_warn) {
      std::ostringstream msg;
      msg << "q_curved: Q(V) is curved (quadratic coefficient " << *e.curvature << " = " << z
          << " bootstrap standard errors); the two densities are not related by a Boltzmann "
             "factor over the fit range (appendix A: e.g. Gaussians of different width)";
      e.warnings.push_back(msg.str());
    }
  }
  if (e.bootstrap_failed > 0) {
    std::ostringstream msg;
    msg << "bootstrap: " << e.bootstrap_failed << " of " << count
        << " replicates had no overlap and were skipped";
    e.warnings.push_back(msg.str());
  }
  return e;
}

}  // namespace edwards::analysis
