// The logistic estimator for all series at once (`--method logistic`): a multinomial
// (softmax) regression of "which series did this tap come from" on V over the pooled taps
// of K series. By Bayes' rule, for series k and the reference r,
//   ln P(k | V)/P(r | V) = ln(n_k P_k(V)/(n_r P_r(V))) = Q_k(V) + ln(n_k/n_r),
// and Q_k(V) = -(β_k - β_r) V - ln Z_k/Z_r is linear in V: one slope and one intercept per
// series, the reference's fixed at 0. Every tap informs every β (as in multiple-histogram
// reweighting), and the β_rel of one fit differ only by a constant whichever series is the
// reference.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "engine/analysis/overlap_histogram.h"

namespace edwards::analysis {

struct MultinomialFit {
  std::vector<double> slope;             ///< of Q_k(V); 0 for the reference
  std::vector<double> intercept;         ///< of Q_k(V), corrected for ln(n_k/n_r)
  std::vector<double> intercept_stderr;  ///< inverse Fisher information (independent taps)
  /// cov(slope_k, slope_l), K × K row-major, inverse Fisher information (independent taps);
  /// the reference's row and column are 0.
  std::vector<double> slope_covariance;
};

/// Series k's slope error: the square root of slope_covariance's diagonal (0 for the reference).
double slope_stderr(const MultinomialFit& fit, std::size_t k);

/// Maximum likelihood by Newton's method (Eigen, step halving when the likelihood does not
/// grow) on standardised V. nullopt for fewer than two samples, a sample of fewer than two
/// taps, or (near) separation, where the estimate does not exist. `start`, when given, is
/// where Newton begins (the bootstrap starts each replicate at the point estimate, which
/// saves most iterations); otherwise a_k = ln(n_k/n_r), b_k = 0.
std::optional<MultinomialFit> multinomial_q_lines(
    const std::vector<std::span<const double>>& samples, std::size_t reference,
    const MultinomialFit* start = nullptr);

/// The fit with bootstrap errors: replicate b refits replicates[k][b] of every series k
/// (the shared replicates of analyze, so the errors include the covariance between
/// series). Entry k is series k's estimate (method "logistic", points = pooled taps,
/// v_range left empty for the caller); the reference's entry has slope and intercept 0.
std::optional<std::vector<OverlapEstimate>> multinomial_overlap(
    const std::vector<std::span<const double>>& samples, std::size_t reference,
    const std::vector<const Replicates*>& replicates);

}  // namespace edwards::analysis
