#include "engine/analysis/stats.h"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace edwards::analysis {

double mean(std::span<const double> x) {
  if (x.empty()) throw std::invalid_argument("mean of an empty sample");
  return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

double standard_deviation(std::span<const double> x) {
  if (x.size() < 2) throw std::invalid_argument("standard deviation needs two values");
  const double m = mean(x);
  double sum2 = 0.0;
  for (const double v : x) sum2 += (v - m) * (v - m);
  return std::sqrt(sum2 / static_cast<double>(x.size() - 1));
}

Interval mean_ci95(double mean_value, double std_value, double n_eff) {
  const double dof = std::max(n_eff - 1.0, 1.0);
  const boost::math::students_t t_dist(dof);
  const double t = boost::math::quantile(t_dist, 0.975);
  const double half = t * std_value / std::sqrt(std::max(n_eff, 1.0));
  return {mean_value - half, mean_value + half};
}

Interval std_ci95(double std_value, double n_eff) {
  const double dof = std::max(n_eff - 1.0, 1.0);
  const boost::math::chi_squared chi2(dof);
  const double upper_q = boost::math::quantile(chi2, 0.975);
  const double lower_q = boost::math::quantile(chi2, 0.025);
  return {std_value * std::sqrt(dof / upper_q), std_value * std::sqrt(dof / lower_q)};
}

std::vector<double> autocorrelation(std::span<const double> x, std::size_t max_lag) {
  const std::size_t n = x.size();
  const double m = mean(x);
  max_lag = std::min(max_lag, n - 1);
  std::vector<double> rho(max_lag + 1, 0.0);
  double c0 = 0.0;
  for (const double v : x) c0 += (v - m) * (v - m);
  if (c0 <= 0.0) {
    rho[0] = 1.0;
    return rho;
  }
  for (std::size_t t = 0; t <= max_lag; ++t) {
    double c = 0.0;
    for (std::size_t i = 0; i + t < n; ++i) c += (x[i] - m) * (x[i + t] - m);
    rho[t] = c / c0;
  }
  return rho;
}

double integrated_autocorrelation_time(std::span<const double> x) {
  const std::size_t n = x.size();
  if (n < 4) return 0.5;
  const double m = mean(x);
  double c0 = 0.0;
  for (const double v : x) c0 += (v - m) * (v - m);
  if (c0 <= 0.0) return 0.5;
  double tau = 0.5;
  for (std::size_t t = 1; t < n / 2; ++t) {
    double c = 0.0;
    for (std::size_t i = 0; i + t < n; ++i) c += (x[i] - m) * (x[i + t] - m);
    tau += c / c0;
    if (static_cast<double>(t) >= kWindowFactor * tau) break;
  }
  return std::max(tau, 0.5);
}

namespace {
// Lag-1 autocorrelation with the biased autocovariance (0 for a constant series).
double lag1_autocorrelation(std::span<const double> x) {
  const double m = mean(x);
  double c0 = 0.0, c1 = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    c0 += (x[i] - m) * (x[i] - m);
    if (i + 1 < x.size()) c1 += (x[i] - m) * (x[i + 1] - m);
  }
  return c0 > 0.0 ? c1 / c0 : 0.0;
}
}  // namespace

BlockingEstimate blocking_standard_error(std::span<const double> x) {
  if (x.size() < 2) throw std::invalid_argument("blocking needs two values");
  std::vector<double> y(x.begin(), x.end());
  BlockingEstimate chosen;
  bool found = false;
  for (int level = 0; level == 0 || y.size() >= kMinBlocks; ++level) {
    const std::size_t n = y.size();
    BlockingEstimate e;
    e.level = level;
    e.block_length = std::size_t{1} << level;
    e.blocks = n;
    e.stderr_mean = standard_deviation(y) / std::sqrt(static_cast<double>(n));
    e.stderr_error = e.stderr_mean / std::sqrt(2.0 * static_cast<double>(n - 1));
    e.lag1 = lag1_autocorrelation(y);
    chosen.stderr_by_level.push_back(e.stderr_mean);
    if (!found) {
      e.plateau = std::abs(e.lag1) < kPlateauLag1 / std::sqrt(static_cast<double>(n));
      e.stderr_by_level = std::move(chosen.stderr_by_level);
      chosen = std::move(e);
      found = chosen.plateau;
    }
    if (n < 2 * kMinBlocks) break;  // the next level would have fewer than kMinBlocks
    for (std::size_t i = 0; i < n / 2; ++i) y[i] = 0.5 * (y[2 * i] + y[2 * i + 1]);
    y.resize(n / 2);
  }
  return chosen;
}

SeriesStatistics series_statistics(std::span<const double> phi) {
  SeriesStatistics s;
  s.n = phi.size();
  s.mean = mean(phi);
  s.std = standard_deviation(phi);
  const double n = static_cast<double>(s.n);
  s.mean_ci95 = mean_ci95(s.mean, s.std, n);
  s.std_ci95 = std_ci95(s.std, n);
  s.tau_int_mean = integrated_autocorrelation_time(phi);
  std::vector<double> squared(phi.size());
  std::transform(phi.begin(), phi.end(), squared.begin(),
                 [m = s.mean](double v) { return (v - m) * (v - m); });
  s.tau_int_var = integrated_autocorrelation_time(squared);
  s.n_eff_mean = n / (2.0 * s.tau_int_mean);
  s.n_eff_var = n / (2.0 * s.tau_int_var);
  s.mean_ci95_autocorr = mean_ci95(s.mean, s.std, s.n_eff_mean);
  s.std_ci95_autocorr = std_ci95(s.std, s.n_eff_var);
  s.blocking = blocking_standard_error(phi);
  s.blocking_var = blocking_standard_error(squared);
  const double sd_squared = standard_deviation(squared);
  s.n_eff_blocking = s.blocking.stderr_mean > 0.0 ? std::pow(s.std / s.blocking.stderr_mean, 2) : n;
  s.n_eff_var_blocking =
      s.blocking_var.stderr_mean > 0.0 ? std::pow(sd_squared / s.blocking_var.stderr_mean, 2) : n;
  // Block means are (nearly) independent at the plateau: Student t with n_k - 1 dof.
  s.mean_ci95_blocking =
      mean_ci95(s.mean, s.blocking.stderr_mean * std::sqrt(static_cast<double>(s.blocking.blocks)),
                static_cast<double>(s.blocking.blocks));
  s.std_ci95_blocking = std_ci95(s.std, s.n_eff_var_blocking);
  return s;
}

double predicted_mean_half_width(double std_value, double tau_int, double n) {
  return mean_ci95(0.0, std_value, n / (2.0 * tau_int)).half_width();
}

double predicted_relative_std_half_width(double tau_int, double n) {
  return std_ci95(1.0, n / (2.0 * tau_int)).half_width();
}

namespace {
// Smallest n in [2, 2^40] with predicate(n) true, for a predicate monotone in n.
template <typename Pred>
std::size_t smallest_n(Pred ok) {
  std::size_t lo = 2;
  std::size_t hi = 4;
  while (!ok(hi)) {
    lo = hi;
    hi *= 2;
    if (hi > (std::size_t{1} << 40)) return hi;
  }
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (ok(mid)) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  return lo;
}
}  // namespace

std::size_t taps_needed_for_mean(double std_value, double tau_int, double target_half_width) {
  return smallest_n([&](std::size_t n) {
    return predicted_mean_half_width(std_value, tau_int, static_cast<double>(n)) <=
           target_half_width;
  });
}

std::size_t taps_needed_for_std(double tau_int, double target_relative_half_width) {
  return smallest_n([&](std::size_t n) {
    return predicted_relative_std_half_width(tau_int, static_cast<double>(n)) <=
           target_relative_half_width;
  });
}

std::vector<std::size_t> precision_prefix_lengths(std::size_t n) {
  std::vector<std::size_t> out;
  for (std::size_t decade = 100; decade < n; decade *= 10) {
    for (const std::size_t k : {std::size_t{1}, std::size_t{2}, std::size_t{5}}) {
      if (decade * k < n) out.push_back(decade * k);
    }
  }
  out.push_back(n);
  return out;
}

PrecisionCurve precision_curve(std::span<const double> phi) {
  PrecisionCurve curve;
  for (const std::size_t k : precision_prefix_lengths(phi.size())) {
    const SeriesStatistics s = series_statistics(phi.first(k));
    curve.taps.push_back(k);
    curve.mean_half_width.push_back(s.mean_ci95_autocorr.half_width());
    curve.std_half_width.push_back(s.std_ci95_autocorr.half_width());
    curve.mean_half_width_textbook.push_back(s.mean_ci95.half_width());
    curve.std_half_width_textbook.push_back(s.std_ci95.half_width());
  }
  return curve;
}

}  // namespace edwards::analysis
