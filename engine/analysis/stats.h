// Sample statistics of a tap series: mean, standard deviation and their 95 % confidence
// intervals, textbook (independent taps) and corrected for the autocorrelation of
// consecutive taps, plus the statistical error against the number of taps.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace edwards::analysis {

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  double half_width() const { return 0.5 * (hi - lo); }
};

/// Arithmetic mean. Requires a non-empty sample.
double mean(std::span<const double> x);

/// Sample standard deviation with the 1/(n-1) normalisation. Requires n >= 2.
double standard_deviation(std::span<const double> x);

/// Textbook 95 % interval of the mean: x̄ ± t_{0.975, n_eff-1} s / sqrt(n_eff)
/// (Student t, Boost.Math). n_eff = n for independent taps.
Interval mean_ci95(double mean_value, double std_value, double n_eff);

/// Textbook 95 % interval of the standard deviation from the chi-square distribution with
/// n_eff - 1 degrees of freedom: [s sqrt((n_eff-1)/χ²_{0.975}), s sqrt((n_eff-1)/χ²_{0.025})].
Interval std_ci95(double std_value, double n_eff);

/// Normalised autocorrelation function ρ(t), t = 0..max_lag, with the biased (1/n)
/// estimator of the autocovariance.
std::vector<double> autocorrelation(std::span<const double> x, std::size_t max_lag);

/// Integrated autocorrelation time τ_int = 1/2 + Σ_{t=1}^{M} ρ(t) (Sokal's convention:
/// Var(x̄) = 2 τ_int σ²/n, τ_int = 1/2 for independent taps), with Sokal's automatic
/// window: M is the smallest lag with M >= kWindowFactor · τ_int(M). Never below 1/2.
double integrated_autocorrelation_time(std::span<const double> x);
inline constexpr double kWindowFactor = 6.0;

/// Everything reported about one series' mean and spread.
struct SeriesStatistics {
  std::size_t n = 0;
  double mean = 0.0;
  double std = 0.0;
  Interval mean_ci95;           ///< textbook, independent taps
  Interval std_ci95;            ///< textbook, independent taps
  double tau_int_mean = 0.5;    ///< τ_int of φ
  double tau_int_var = 0.5;     ///< τ_int of (φ - φ̄)², governs the error of σ
  double n_eff_mean = 0.0;      ///< n / (2 τ_int_mean)
  double n_eff_var = 0.0;       ///< n / (2 τ_int_var)
  Interval mean_ci95_autocorr;  ///< with n_eff_mean in place of n
  Interval std_ci95_autocorr;   ///< with n_eff_var in place of n
};

SeriesStatistics series_statistics(std::span<const double> phi);

/// Predicted autocorrelation-corrected half-width of the 95 % interval of the mean after n
/// taps, for a series with standard deviation `std_value` and correlation time `tau_int`.
double predicted_mean_half_width(double std_value, double tau_int, double n);

/// Predicted autocorrelation-corrected half-width of the 95 % interval of σ after n taps,
/// relative to σ (a pure function of n_eff = n / (2 tau_int)).
double predicted_relative_std_half_width(double tau_int, double n);

/// Smallest number of taps whose predicted half-width of the mean is <= target.
std::size_t taps_needed_for_mean(double std_value, double tau_int, double target_half_width);

/// Smallest number of taps whose predicted relative half-width of σ is <= target.
std::size_t taps_needed_for_std(double tau_int, double target_relative_half_width);

/// Half-widths measured on the first n taps of the series, n from `taps`.
struct PrecisionCurve {
  std::vector<std::size_t> taps;
  std::vector<double> mean_half_width;           ///< autocorrelation-corrected, measured
  std::vector<double> std_half_width;            ///< autocorrelation-corrected, measured
  std::vector<double> mean_half_width_textbook;  ///< textbook, measured
  std::vector<double> std_half_width_textbook;   ///< textbook, measured
};

/// Prefix lengths 100, 200, 500, 1000, 2000, 5000, ... below n, and n itself.
std::vector<std::size_t> precision_prefix_lengths(std::size_t n);

PrecisionCurve precision_curve(std::span<const double> phi);

}  // namespace edwards::analysis
