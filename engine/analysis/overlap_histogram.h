// The overlapping-histogram method (paper, eqs. (Qdefinition), (overlappinghistofit)):
//   Q(V) = ln P(V, β1)/P(V, β0) = -(β1 - β0) V - ln Z(β1)/Z(β0),
// estimated with kernel densities of V = V_g/φ, fitted by a straight line where both
// densities exceed 5 % of their maxima.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/analysis/block_bootstrap.h"
#include "engine/analysis/kde.h"

namespace edwards::analysis {

/// The fraction of its maximum that a density must exceed to enter the fit range.
inline constexpr double kOverlapLevel = 0.05;
/// Fewer taps of either series inside the fit range than this: "no overlap".
inline constexpr std::size_t kMinTapsInOverlap = 10;

struct Range {
  double lo = 0.0;
  double hi = 0.0;
  bool empty() const { return !(hi > lo); }
};

/// From the first to the last point where the density exceeds level × its maximum, found
/// on 128 points over [min - 3h, max + 3h] and refined by linear interpolation.
Range superlevel_range(const KernelDensity& density, double level = kOverlapLevel);

/// Intersection of the two superlevel ranges (empty when they do not overlap).
Range overlap_range(const KernelDensity& a, const KernelDensity& b, double level = kOverlapLevel);

/// Number of values inside [range.lo, range.hi].
std::size_t count_inside(std::span<const double> x, Range range);

struct QCurve {
  std::vector<double> v;
  std::vector<double> q;
};

/// Q(V) = ln(P_series(V)/P_reference(V)) on `points` equally spaced V in the range.
QCurve q_curve(const KernelDensity& series, const KernelDensity& reference, Range range,
               std::size_t points);

/// Least-squares straight line q = intercept + slope v, its r², and the coefficient of a
/// least-squares parabola q = c0 + c1 (v - v_mid) + curvature (v - v_mid)² on the same
/// points (v_mid the middle of the range): the curvature is 0 for a canonical ensemble,
/// and −(1/σ1² − 1/σ0²)/2 for two Gaussians (appendix A, eq. (qgauss)).
struct LineFit {
  double slope = 0.0;
  double intercept = 0.0;
  double r2 = 0.0;
  double curvature = 0.0;
};
LineFit fit_q_line(const QCurve& curve);

/// One estimate of Q's straight line, from either estimator, with its uncertainties.
struct OverlapEstimate {
  std::string method;  ///< "kde" or "logistic"
  double slope = 0.0;
  double intercept = 0.0;
  double slope_stderr = 0.0;                  ///< block bootstrap over taps
  double intercept_stderr = 0.0;              ///< block bootstrap over taps
  std::optional<double> r2;                   ///< kde only: r² of the line over the grid points
  Range v_range;                              ///< where both densities exceed 5 % of their maxima
  std::size_t points = 0;                     ///< kde: grid points fitted; logistic: pooled taps
  std::optional<double> curvature;            ///< kde only, see LineFit
  std::optional<double> curvature_stderr;     ///< kde only, block bootstrap
  std::size_t bootstrap_replicates = 0;       ///< replicates that produced a fit
  std::size_t bootstrap_failed = 0;           ///< replicates without overlap (skipped)
  std::optional<double> slope_stderr_fisher;  ///< logistic only: inverse Fisher information
  std::vector<double> slope_replicates;       ///< per bootstrap replicate, NaN where none
  std::vector<double> intercept_replicates;   ///< per bootstrap replicate, NaN where none
  std::vector<std::string> warnings;
};

struct OverlapOptions {
  Kernel kernel = Kernel::kGaussian;
  std::size_t points = 200;
  std::size_t bootstrap = 200;  ///< replicates; 0 for no error estimate
  std::uint64_t seed = 1;
  std::size_t block_length_series = 1;
  std::size_t block_length_reference = 1;
  double curvature_z_warn = 3.0;  ///< warn when |curvature| > this × its stderr
};

/// Point estimate only: densities with Silverman's bandwidth of each sample, Q, straight
/// line. nullopt when the series and the reference do not overlap (empty range, or fewer
/// than kMinTapsInOverlap taps of either inside it).
struct KdeOverlapPoint {
  LineFit fit;
  Range range;
  QCurve curve;
};
std::optional<KdeOverlapPoint> kde_overlap_point(std::span<const double> series_v,
                                                 std::span<const double> reference_v, Kernel kernel,
                                                 std::size_t points);

/// The point estimate and its block-bootstrap standard errors; nullopt without overlap.
/// Warns ("q_curved") when the curvature differs from 0 by more than curvature_z_warn
/// bootstrap standard errors. Draws options.bootstrap replicates of each series from one
/// generator seeded with options.seed.
std::optional<OverlapEstimate> kde_overlap(std::span<const double> series_v,
                                           std::span<const double> reference_v,
                                           const OverlapOptions& options);

/// The same with given replicates (replicate b of the series is paired with replicate b
/// of the reference; options.bootstrap and the seed are not used).
std::optional<OverlapEstimate> kde_overlap(std::span<const double> series_v,
                                           std::span<const double> reference_v,
                                           const OverlapOptions& options,
                                           const Replicates& series_replicates,
                                           const Replicates& reference_replicates);

/// Replicates of both series drawn alternately from one generator seeded with
/// options.seed (the pairwise estimators' own bootstrap).
std::pair<Replicates, Replicates> draw_pair_replicates(std::span<const double> series_v,
                                                       std::span<const double> reference_v,
                                                       const OverlapOptions& options);

}  // namespace edwards::analysis
