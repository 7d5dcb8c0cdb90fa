// Exact samples from the ideal-quadron canonical ensemble (paper, eq. (iqZ)): N independent
// cells, each of volume v in [V0 - Δ, V0 + Δ] with density ∝ e^{-βv}; the total volume
// W = Σ v and φ = V_g/W. Known answers for testing the analysis.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace edwards::analysis {

struct QuadronEnsemble {
  std::size_t cells = 73;   ///< N z̄ (or Ñ, the number of independent cells)
  double v0 = 0.0;          ///< V0, mean cell volume at β = 0
  double delta = 0.0;       ///< Δ, half-width of the cell volume interval
  double grain_area = 0.0;  ///< V_g

  /// The ensemble whose ideal-quadron limits are φ_rlp (β → 0) and φ_rcp (β → ∞),
  /// eqs. (phirlp), (phircp): V0 = V_g/(N φ_rlp), V0 - Δ = V_g/(N φ_rcp).
  static QuadronEnsemble from_packing_limits(std::size_t cells, double grain_area, double phi_rlp,
                                             double phi_rcp);

  /// ln Z(β) = N [ln(sinh βΔ/(βΔ)) - β V0] (eq. (iqZ)); Z's β-independent factor (2Δ)^N
  /// from the density of states is left out, so only differences are meaningful.
  double log_partition(double beta) const;

  /// ⟨W⟩ = N (V0 - Δ L(βΔ)) (eq. (meanvolumeideal)).
  double mean_volume(double beta) const;

  /// σ_W² = N Δ² L'(βΔ) (eq. (sigmaVvonv)).
  double volume_variance(double beta) const;

  /// One cell volume from its truncated exponential, by inverting its CDF at u in [0, 1).
  double cell_volume(double beta, double u) const;

  /// `taps` independent values of φ = V_g / W at inverse compactivity β.
  std::vector<double> sample_phi(double beta, std::size_t taps, std::uint64_t seed) const;
};

}  // namespace edwards::analysis
