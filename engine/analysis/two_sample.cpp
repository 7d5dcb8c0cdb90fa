#include "engine/analysis/two_sample.h"

#include <algorithm>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/analysis/stats.h"

namespace edwards::analysis {

double kolmogorov_survival(double lambda) {
  if (lambda <= 0.0) return 1.0;
  // Two forms of the same function, each summed where it converges in a few terms (as
  // Numerical Recipes does): for small λ the theta-function form of the distribution K(λ),
  //   K(λ) = √(2π)/λ Σ_{k≥1} exp(−(2k − 1)² π² / (8 λ²)),
  // for large λ the alternating series of Q = 1 − K.
  constexpr double kPi = 3.14159265358979323846;
  if (lambda < 1.18) {
    const double y = std::exp(-kPi * kPi / (8.0 * lambda * lambda));
    const double y8 = std::pow(y, 8.0);  // (2k − 1)² − 1 = 8, 24, 48: y^(8·...) factors
    const double k =
        std::sqrt(2.0 * kPi) / lambda * y * (1.0 + y8 + std::pow(y8, 3.0) + std::pow(y8, 6.0));
    return std::clamp(1.0 - k, 0.0, 1.0);
  }
  const double x = std::exp(-2.0 * lambda * lambda);
  // 2 (x − x⁴ + x⁹ − x¹⁶): the fifth term is below 1e-30 for λ ≥ 1.18.
  return std::clamp(2.0 * (x - std::pow(x, 4.0) + std::pow(x, 9.0) - std::pow(x, 16.0)), 0.0, 1.0);
}

double kolmogorov_smirnov_distance(std::span<const double> a, std::span<const double> b) {
  std::vector<double> x(a.begin(), a.end());
  std::vector<double> y(b.begin(), b.end());
  std::sort(x.begin(), x.end());
  std::sort(y.begin(), y.end());
  const auto n = static_cast<double>(x.size());
  const auto m = static_cast<double>(y.size());
  std::size_t i = 0;
  std::size_t j = 0;
  double d = 0.0;
  // Walk both sorted samples; at each distinct value both ECDFs have taken all its copies.
  while (i < x.size() && j < y.size()) {
    const double v = std::min(x[i], y[j]);
    while (i < x.size() && x[i] == v) ++i;
    while (j < y.size() && y[j] == v) ++j;
    d = std::max(d, std::abs(static_cast<double>(i) / n - static_cast<double>(j) / m));
  }
  return d;
}

namespace {

std::vector<double> standardised(std::span<const double> x, double mean_value, double std_value) {
  std::vector<double> z(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) z[k] = (x[k] - mean_value) / std_value;
  return z;
}

}  // namespace

TwoSampleComparison compare_two_samples(std::span<const double> a, std::span<const double> b) {
  const std::span<const double> series[2] = {a, b};
  SeriesStatistics s[2];
  for (int k = 0; k < 2; ++k) {
    const std::string which = k == 0 ? "the first series" : "the second series";
    if (series[k].size() < 20) {
      throw std::invalid_argument(which + ": " + std::to_string(series[k].size()) +
                                  " taps, the comparison needs at least 20");
    }
    s[k] = series_statistics(series[k]);
    if (is_constant(s[k].mean, s[k].std)) {
      throw std::invalid_argument(which + ": constant, no spread");
    }
  }
  TwoSampleComparison out;
  out.mean_difference = s[0].mean - s[1].mean;
  out.std_ratio = s[0].std / s[1].std;
  for (int k = 0; k < 2; ++k) {
    out.n_eff[k] = s[k].n_eff_mean;
    out.n_eff_var[k] = s[k].n_eff_var;
  }

  // Welch's t on the effective sizes.
  const double v0 = s[0].std * s[0].std / s[0].n_eff_mean;
  const double v1 = s[1].std * s[1].std / s[1].n_eff_mean;
  out.mean.statistic = out.mean_difference / std::sqrt(v0 + v1);
  out.mean_dof = (v0 + v1) * (v0 + v1) /
                 (v0 * v0 / (s[0].n_eff_mean - 1.0) + v1 * v1 / (s[1].n_eff_mean - 1.0));
  const boost::math::students_t t(out.mean_dof);
  out.mean.p_value =
      2.0 * boost::math::cdf(boost::math::complement(t, std::abs(out.mean.statistic)));

  // F test, two-sided.
  out.variance.statistic = out.std_ratio * out.std_ratio;
  const boost::math::fisher_f f(s[0].n_eff_var - 1.0, s[1].n_eff_var - 1.0);
  const double lower = boost::math::cdf(f, out.variance.statistic);
  out.variance.p_value = std::min(1.0, 2.0 * std::min(lower, 1.0 - lower));

  // Kolmogorov–Smirnov on the standardised series.
  const std::vector<double> za = standardised(a, s[0].mean, s[0].std);
  const std::vector<double> zb = standardised(b, s[1].mean, s[1].std);
  out.shape.statistic = kolmogorov_smirnov_distance(za, zb);
  const double ne = out.n_eff[0] * out.n_eff[1] / (out.n_eff[0] + out.n_eff[1]);
  out.shape.p_value = kolmogorov_survival(std::sqrt(ne) * out.shape.statistic);
  return out;
}

}  // namespace edwards::analysis
