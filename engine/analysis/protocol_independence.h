// Protocol independence as a number: fit the ideal-quadron model to each protocol's series
// separately and report how far the fitted parameters and the β(φ̄) curves lie apart, in
// units of their combined errors (the paper's claim: one curve for all protocols).
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/analysis/ideal_quadron.h"

namespace edwards::analysis {

/// β_rel(φ̄) of a fitted model: (N z̄/V_g)/(1/Δ_φ) · L⁻¹((1/φ_rlp - 1/φ̄) Δ_φ) - β0, and
/// its standard error from the parameter covariance (delta method).
struct CurvePoint {
  double beta_rel = 0.0;
  double stderr_ = 0.0;
};
CurvePoint quadron_beta_rel_curve(double phi, const QuadronFit& fit, const PackingLimits& limits);

struct ProtocolComparison {
  std::string a, b;
  double nz_over_vg_difference = 0.0;  ///< a_A - a_B (of the joint fit when `joint`)
  double beta0_difference = 0.0;
  double z_nz_over_vg = 0.0;  ///< (a_A - a_B)/σ(a_A - a_B)
  double z_beta0 = 0.0;
  double mahalanobis = 0.0;  ///< sqrt(Δᵀ C_Δ⁻¹ Δ) over both parameters
  double p_value = 1.0;      ///< of Δᵀ C_Δ⁻¹ Δ under χ² with 2 degrees of freedom
  /// true: Δ and C_Δ = C_A + C_B - C_AB - C_BA from one fit of both protocols together
  /// (fit_ideal_quadron_groups), which keeps the reference's sample shared by all β_rel
  /// from counting in both errors; false: two separate fits taken as independent.
  bool joint = false;
  bool curves_overlap = false;  ///< the two φ̄ ranges overlap
  double curve_max_z = 0.0;     ///< max over 50 φ̄ in the common range of |Δβ_rel| / σ
  double curve_max_z_phi = 0.0;
};

/// `cross`: cov((a_A, β0_A), (a_B, β0_B)), row-major (zero for independent fits).
ProtocolComparison compare_protocols(const std::string& name_a, const QuadronFit& a,
                                     double phi_lo_a, double phi_hi_a, const std::string& name_b,
                                     const QuadronFit& b, double phi_lo_b, double phi_hi_b,
                                     const PackingLimits& limits,
                                     const std::array<double, 4>& cross = {});

/// One protocol's own quadron fit over its series.
struct ProtocolFit {
  std::string protocol;
  std::size_t series = 0;
  std::optional<QuadronFit> fit;  ///< none: `error` says why
  double phi_lo = 0.0;            ///< with the fit: the range of the series' φ̄
  double phi_hi = 0.0;
  std::optional<std::string> error;
};

struct ProtocolIndependence {
  std::vector<ProtocolFit> protocols;           ///< by label, each protocol's own fit
  std::vector<ProtocolComparison> comparisons;  ///< every pair of fitted protocols
  std::optional<std::string> joint_error;       ///< why the joint fit failed, if it did
};

ProtocolIndependence protocol_independence(
    const std::map<std::string, std::vector<QuadronPoint>>& by_protocol,
    const PackingLimits& limits);

}  // namespace edwards::analysis
