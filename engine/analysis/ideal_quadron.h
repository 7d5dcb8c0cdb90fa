// The ideal-quadron fit (paper, eq. (phiidealquadr)):
//   1/φ̄ = 1/φ_rlp + N z̄/(V_g β) - (1/Δ_φ) coth(β V_g/(Δ_φ N z̄)),
//   1/Δ_φ = 1/φ_rlp - 1/φ_rcp,  β = β_rel + β0,
// written as 1/φ̄ = 1/φ_rlp - (1/Δ_φ) L(x), x = β (1/Δ_φ)/(N z̄/V_g), L the Langevin
// function. Fitted parameters: N z̄/V_g and β0.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace edwards::analysis {

struct PackingLimits {
  double phi_rlp = 0.81;
  double phi_rcp = 0.855;
  double inverse_delta_phi() const { return 1.0 / phi_rlp - 1.0 / phi_rcp; }
};

/// 1/φ̄(β) of eq. (phiidealquadr) for nz_over_vg = N z̄/V_g.
double quadron_inverse_phi(double beta, double nz_over_vg, const PackingLimits& limits);

/// ∂(1/φ̄)/∂β.
double quadron_inverse_phi_dbeta(double beta, double nz_over_vg, const PackingLimits& limits);

/// ln Z(β) - ln Z(β0) from eq. (iqZ) with N z̄ = nz_over_vg V_g, Δ = (1/Δ_φ)/nz_over_vg and
/// V0 = 1/(nz_over_vg φ_rlp) (eqs. (phirlp), (phircp)):
///   N z̄ [ln(sinh βΔ/(βΔ)) - ln(sinh β0Δ/(β0Δ))] - V_g (β - β0)/φ_rlp.
double quadron_ln_z_rel(double beta_rel, double beta0, double nz_over_vg, double grain_area,
                        const PackingLimits& limits);

/// σ_φ predicted by eq. (volflukbetarelation), σ_φ² = (φ̄²/V_g) ∂φ̄/∂β, with φ̄(β) the model.
double quadron_phi_std(double beta, double nz_over_vg, double grain_area,
                       const PackingLimits& limits);

/// One point per series: β_rel ± its standard error, 1/φ̄ ± its standard error.
struct QuadronPoint {
  double beta_rel = 0.0;
  double beta_rel_stderr = 0.0;
  double inverse_phi = 0.0;
  double inverse_phi_stderr = 0.0;
  /// Optional bootstrap replicates of both (replicate b shared by all points, so that
  /// their covariance across points is kept); NaN where a replicate has no value.
  std::vector<double> beta_rel_replicates;
  std::vector<double> inverse_phi_replicates;
};

struct QuadronFit {
  double nz_over_vg = 0.0;
  double nz_over_vg_stderr = 0.0;
  double beta0 = 0.0;
  double beta0_stderr = 0.0;
  double covariance_nz_beta0 = 0.0;  ///< cov(nz_over_vg, beta0)
  double residual_rms = 0.0;         ///< rms of 1/φ̄ - model, unweighted
  double chi2 = 0.0;                 ///< with the effective variances below
  int dof = 0;                       ///< points - 2
  int points = 0;
  /// true when the residuals were weighted with their bootstrap covariance (generalised
  /// least squares), false for independent effective variances.
  bool correlated = false;
};

/// Weighted least squares with Eigen's Levenberg–Marquardt solver. Each point's weight is
/// the effective variance σ_y² + (∂(1/φ̄)/∂β · σ_β)² (errors in both coordinates),
/// re-evaluated at the current parameters in five outer passes. Starting point: for a
/// trial N z̄/V_g the model is linear in β after inverting L, so a straight-line fit of
/// L⁻¹((1/φ_rlp - 1/φ̄)Δ_φ) against β_rel gives both parameters. The covariance is the
/// inverse of JᵀJ, scaled by χ²/dof when that exceeds 1 (always, for an unweighted fit,
/// which is used when any point has a zero error).
/// When every point has replicates (at least points + 2 usable ones), the fit is
/// generalised least squares instead: in each pass the covariance C of the residuals
/// 1/φ̄_i − model(β_rel,i + β0) is taken over the replicates at the current parameters and
/// the residuals are whitened with its Cholesky factor. That keeps what the points share
/// (every β_rel shares the reference's sample; a series' own fluctuation moves β_rel and
/// 1/φ̄ together, nearly along the curve), which independent variances overstate.
/// nullopt (with `error` set) when
/// fewer than two points or the data do not fall inside the model's range.
std::optional<QuadronFit> fit_ideal_quadron(const std::vector<QuadronPoint>& points,
                                            const PackingLimits& limits, std::string* error);

/// One (N z̄/V_g, β0) per group of points, fitted together: the same generalised least
/// squares as fit_ideal_quadron, with the residual covariance taken over all points at once,
/// so that what groups share (every β_rel shares the reference's sample) correlates their
/// parameters instead of counting twice in a comparison.
struct GroupedQuadronFit {
  std::vector<double> nz_over_vg;  ///< by group
  std::vector<double> beta0;
  /// Row-major, 2G × 2G, in the order (N z̄/V_g, β0) of group 0, then group 1, …
  std::vector<double> covariance;
  double residual_rms = 0.0;
  double chi2 = 0.0;
  int dof = 0;  ///< points - 2G
  int points = 0;
  bool correlated = false;
};

/// `group[i]` in [0, G) for every point, G = start_nz.size() (≥ 2 points in each group);
/// start_nz and start_beta0: the starting parameters of each group (its own fit's).
std::optional<GroupedQuadronFit> fit_ideal_quadron_groups(const std::vector<QuadronPoint>& points,
                                                          const std::vector<std::size_t>& group,
                                                          const std::vector<double>& start_nz,
                                                          const std::vector<double>& start_beta0,
                                                          const PackingLimits& limits,
                                                          std::string* error);

/// Group g of a grouped fit as a QuadronFit (its parameters and their 2 × 2 block of the
/// covariance; the fit-wide χ², dof and points).
QuadronFit group_fit(const GroupedQuadronFit& fit, std::size_t g);

}  // namespace edwards::analysis
