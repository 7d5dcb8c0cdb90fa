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

/// Whether a series with this mean and standard deviation is constant: rounding leaves a
/// spread of ~1e-16 |mean| in a series of equal values (60 × 0.81 has σ ≈ 1e-16), so σ at or
/// below 1e-12 |mean| counts as none. No density, test or compactivity exists for it.
inline bool is_constant(double mean_value, double std_value) {
  return !(std_value > 1e-12 * (mean_value < 0.0 ? -mean_value : mean_value));
}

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

/// Flyvbjerg–Petersen blocking: the series is replaced again and again by the means of
/// consecutive pairs; at level k (blocks of 2^k taps, n_k of them) the error of the mean is
/// estimated as s_k/sqrt(n_k), s_k the standard deviation of the block means. The estimate
/// grows with k until the blocks are longer than the correlation and then stays on a
/// plateau. Plateau rule: the first level whose block means have a lag-1 autocorrelation
/// below kPlateauLag1/sqrt(n_k) (one standard error of that estimate for uncorrelated
/// means; 1.96 would stop too early for short series, where the test has little power),
/// among the levels with at least kMinBlocks blocks; when none qualifies, the last such
/// level, with `plateau` false.
struct BlockingEstimate {
  int level = 0;
  std::size_t block_length = 1;
  std::size_t blocks = 0;
  double stderr_mean = 0.0;   ///< s_k/sqrt(n_k)
  double stderr_error = 0.0;  ///< its own error, stderr/sqrt(2 (n_k - 1))
  double lag1 = 0.0;          ///< lag-1 autocorrelation of the block means at that level
  bool plateau = false;
  std::vector<double> stderr_by_level;  ///< s_k/sqrt(n_k) for every level with >= kMinBlocks
};
inline constexpr std::size_t kMinBlocks = 16;
inline constexpr double kPlateauLag1 = 1.0;

/// Requires at least 2 values; below kMinBlocks only level 0 exists.
BlockingEstimate blocking_standard_error(std::span<const double> x);

/// Everything reported about one series' mean and spread.
struct SeriesStatistics {
  std::size_t n = 0;
  double mean = 0.0;
  double std = 0.0;
  Interval mean_ci95;               ///< textbook, independent taps
  Interval std_ci95;                ///< textbook, independent taps
  double tau_int_mean = 0.5;        ///< τ_int of φ
  double tau_int_var = 0.5;         ///< τ_int of (φ - φ̄)², governs the error of σ
  double n_eff_mean = 0.0;          ///< n / (2 τ_int_mean)
  double n_eff_var = 0.0;           ///< n / (2 τ_int_var)
  Interval mean_ci95_autocorr;      ///< with n_eff_mean in place of n
  Interval std_ci95_autocorr;       ///< with n_eff_var in place of n
  BlockingEstimate blocking;        ///< of φ
  BlockingEstimate blocking_var;    ///< of (φ - φ̄)², for the interval of σ
  double n_eff_blocking = 0.0;      ///< s²/stderr², s the sample standard deviation of φ
  double n_eff_var_blocking = 0.0;  ///< the same for (φ - φ̄)²
  Interval mean_ci95_blocking;      ///< x̄ ± t_{n_k - 1} · blocking stderr
  Interval std_ci95_blocking;       ///< std_ci95 with n_eff_var_blocking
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
