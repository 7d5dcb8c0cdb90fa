// Several references (issue: "with several references the β curves must differ only by a
// constant, and the tool reports that spread"). For each series i with an estimate against
// both the primary reference P and another reference R,
//   d_i = (β_i - β_P) - (β_i - β_R) = β_R - β_P
// for every i if the ensembles are canonical. The test fits that one constant and asks
// whether the d_i scatter about it more than their errors allow.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace edwards::analysis {

struct ConstantOffsetTest {
  double offset = 0.0;         ///< generalised-least-squares constant, = β_R - β_P
  double offset_stderr = 0.0;  ///< sqrt(1/(1ᵀ C⁻¹ 1))
  /// (d_i - c_{-i})/σ(d_i - c_{-i}): series i against the GLS constant of the others,
  /// in units of the error of that difference (from C); 0 for a single series.
  std::vector<double> deviation_sigma;
  double rms_deviation_sigma = 0.0;
  double max_deviation_sigma = 0.0;  ///< largest |deviation_sigma|
  std::size_t max_deviation_index = 0;
  double chi2 = 0.0;              ///< (d - offset 1)ᵀ C⁻¹ (d - offset 1)
  int dof = 0;                    ///< m - 1
  std::optional<double> p_value;  ///< of chi2 under χ²(dof), Boost.Math; none for dof 0
  std::size_t replicates = 0;     ///< bootstrap replicates the covariance was taken from
};

/// d: one value per series; d_replicates[i][b]: its value in bootstrap replicate b, the
/// replicates shared across series so that C, their sample covariance, includes what the
/// d_i share (every d_i depends on the samples of P and R). Replicates with a non-finite
/// value are left out. nullopt (with `error`) for no series, fewer than m + 2 usable
/// replicates, or a singular C.
std::optional<ConstantOffsetTest> constant_offset_test(
    const std::vector<double>& d, const std::vector<std::vector<double>>& d_replicates,
    std::string* error);

}  // namespace edwards::analysis
