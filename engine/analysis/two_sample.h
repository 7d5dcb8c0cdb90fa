// Whether two tap series come from the same steady state: the paper's time-step check (the
// same point at two time steps) and any side-by-side comparison. Three tests, each with its
// p-value, all on effective sample sizes n_eff = n / (2 τ_int) so that the correlation of
// consecutive taps does not make them overconfident (stats.h):
//   mean:     Welch's t, t = (x̄1 − x̄2) / sqrt(s1²/n1 + s2²/n2), Welch–Satterthwaite dof;
//   variance: the F test, F = s1²/s2² with (n1 − 1, n2 − 1) dof (with the n_eff of (φ − φ̄)²);
//   shape:    two-sample Kolmogorov–Smirnov on the standardised series (each minus its mean,
//             over its standard deviation), so that it sees the shape only; its p-value is the
//             asymptotic Kolmogorov one with the effective sizes, conservative here because the
//             means and widths were fitted (as Lilliefors's is for one sample).
#pragma once

#include <cstddef>
#include <span>

namespace edwards::analysis {

struct TwoSampleTest {
  double statistic = 0.0;
  double p_value = 1.0;
};

struct TwoSampleComparison {
  double mean_difference = 0.0;  ///< x̄1 − x̄2
  double std_ratio = 1.0;        ///< s1 / s2
  TwoSampleTest mean;            ///< Welch's t
  double mean_dof = 0.0;         ///< its Welch–Satterthwaite degrees of freedom
  TwoSampleTest variance;        ///< F = s1² / s2²
  TwoSampleTest shape;           ///< D, the largest distance of the standardised ECDFs
  double n_eff[2] = {0.0, 0.0};  ///< for the mean, of each series
  double n_eff_var[2] = {0.0, 0.0};
};

/// Complementary Kolmogorov distribution Q(λ) = 2 Σ_{k≥1} (−1)^{k−1} exp(−2 k² λ²): the
/// asymptotic probability that √n D exceeds λ. 1 for λ ≤ 0.
double kolmogorov_survival(double lambda);

/// Largest distance between the empirical distribution functions of a and b.
double kolmogorov_smirnov_distance(std::span<const double> a, std::span<const double> b);

/// Needs at least 20 taps in each series (as the normality test) and a non-zero spread;
/// std::invalid_argument otherwise, naming which series.
TwoSampleComparison compare_two_samples(std::span<const double> a, std::span<const double> b);

}  // namespace edwards::analysis
