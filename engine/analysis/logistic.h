// The logistic estimator of Q's straight line (`--method logistic`). With the pooled taps
// of a series (label 1, n1 taps) and the reference (label 0, n0 taps), Bayes' rule gives
//   logit P(label 1 | V) = ln(n1 P1(V) / (n0 P0(V))) = Q(V) + ln(n1/n0),
// and Q(V) = -(β1 - β0) V - ln Z1/Z0 (eq. (overlappinghistofit)) is linear in V. So a
// logistic regression of the label on V estimates Q's slope directly, and its intercept
// minus ln(n1/n0) is Q's intercept: no density estimate, no bandwidth, no fit range.
#pragma once

#include <optional>
#include <span>

#include "engine/analysis/overlap_histogram.h"

namespace edwards::analysis {

struct LogisticFit {
  double slope = 0.0;             ///< of Q(V)
  double intercept = 0.0;         ///< of Q(V), corrected for ln(n1/n0)
  double slope_stderr = 0.0;      ///< inverse Fisher information (independent taps)
  double intercept_stderr = 0.0;  ///< inverse Fisher information (independent taps)
};

/// Maximum-likelihood fit by Newton's method on standardised V. nullopt when the two
/// samples are (nearly) separable, where the maximum-likelihood estimate does not exist.
std::optional<LogisticFit> logistic_q_line(std::span<const double> series_v,
                                           std::span<const double> reference_v);

/// The fit with block-bootstrap standard errors (options.bootstrap replicates, seed,
/// block lengths); v_range is the KDE overlap range, reported for comparison; nullopt
/// without overlap (same rule as the KDE estimator, so both methods accept the same pairs).
std::optional<OverlapEstimate> logistic_overlap(std::span<const double> series_v,
                                                std::span<const double> reference_v,
                                                const OverlapOptions& options);

/// The same with given replicates (replicate b of each paired).
std::optional<OverlapEstimate> logistic_overlap(std::span<const double> series_v,
                                                std::span<const double> reference_v,
                                                const OverlapOptions& options,
                                                const Replicates& series_replicates,
                                                const Replicates& reference_replicates);

}  // namespace edwards::analysis
