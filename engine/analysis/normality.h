// χ² goodness-of-fit test of normality at the 5 % level (paper, section "Determination of
// compactivity...": the hypothesis is rejected for every 3000-tap series, not for 100 taps).
#pragma once

#include <cstddef>
#include <span>

namespace edwards::analysis {

struct NormalityTest {
  double statistic = 0.0;
  int bins = 0;
  int dof = 0;  ///< bins - 3: the mean and the standard deviation are estimated
  double p_value = 1.0;
  bool rejected_at_5pct = false;
};

/// Number of bins: k = ceil(2 n^(2/5)) (Moore's rule for equiprobable bins), capped so that
/// every bin expects at least 5 taps (k <= n/5), and at least 4 so that dof >= 1.
int normality_bin_count(std::size_t n);

/// Pearson's χ² test against the normal distribution with the sample's mean and standard
/// deviation, on k bins that are equiprobable under that normal (edges at x̄ + s Φ⁻¹(j/k)).
/// p-value from Boost.Math's χ² distribution with k - 3 degrees of freedom. Needs n >= 20.
NormalityTest chi_square_normality(std::span<const double> x);

}  // namespace edwards::analysis
