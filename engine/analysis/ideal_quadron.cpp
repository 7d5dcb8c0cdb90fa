#include "engine/analysis/ideal_quadron.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/LevenbergMarquardt>

#include "engine/analysis/langevin.h"

namespace edwards::analysis {

double quadron_inverse_phi(double beta, double nz_over_vg, const PackingLimits& limits) {
  const double c = limits.inverse_delta_phi();
  return 1.0 / limits.phi_rlp - c * langevin(beta * c / nz_over_vg);
}

double quadron_inverse_phi_dbeta(double beta, double nz_over_vg, const PackingLimits& limits) {
  const double c = limits.inverse_delta_phi();
  return -c * c / nz_over_vg * langevin_derivative(beta * c / nz_over_vg);
}

double quadron_ln_z_rel(double beta_rel, double beta0, double nz_over_vg, double grain_area,
                        const PackingLimits& limits) {
  const double delta = limits.inverse_delta_phi() / nz_over_vg;
  const double nz = nz_over_vg * grain_area;
  return nz * (log_sinhc((beta_rel + beta0) * delta) - log_sinhc(beta0 * delta)) -
         grain_area * beta_rel / limits.phi_rlp;
}

double quadron_phi_std(double beta, double nz_over_vg, double grain_area,
                       const PackingLimits& limits) {
  const double y = quadron_inverse_phi(beta, nz_over_vg, limits);
  const double phi = 1.0 / y;
  const double dphi_dbeta = -quadron_inverse_phi_dbeta(beta, nz_over_vg, limits) / (y * y);
  return std::sqrt(std::max(phi * phi / grain_area * dphi_dbeta, 0.0));
}

namespace {

// Whitened residuals W (1/φ̄_i - model) in scaled parameters p = (a/a_scale, β0/b_scale);
// W = diag(1/σ_i) for independent points, L⁻¹ (C = L Lᵀ) for correlated ones.
struct QuadronResiduals : Eigen::DenseFunctor<double> {
  QuadronResiduals(const std::vector<QuadronPoint>& pts, const Eigen::MatrixXd& w,
                   const PackingLimits& lim, double a_s, double b_s)
      : Eigen::DenseFunctor<double>(2, static_cast<int>(pts.size())),
        points(pts),
        whiten(w),
        limits(lim),
        a_scale(a_s),
        b_scale(b_s) {}

  int operator()(const InputType& p, ValueType& r) const {
    const double a = p(0) * a_scale, b0 = p(1) * b_scale;
    if (!(a > 0.0)) {
      r.setConstant(1e30);
      return 0;
    }
    Eigen::VectorXd raw(static_cast<Eigen::Index>(points.size()));
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double model = quadron_inverse_phi(points[i].beta_rel + b0, a, limits);
      raw(static_cast<Eigen::Index>(i)) = points[i].inverse_phi - model;
    }
    r = whiten * raw;
    return 0;
  }

  int df(const InputType& p, JacobianType& j) const {
    const double a = p(0) * a_scale, b0 = p(1) * b_scale;
    const double c = limits.inverse_delta_phi();
    Eigen::MatrixXd raw(static_cast<Eigen::Index>(points.size()), 2);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double beta = points[i].beta_rel + b0;
      const double x = beta * c / a;
      const double dmodel_dx = -c * langevin_derivative(x);
      const auto k = static_cast<Eigen::Index>(i);
      raw(k, 0) = -dmodel_dx * (-x / a) * a_scale;
      raw(k, 1) = -dmodel_dx * (c / a) * b_scale;
    }
    j = whiten * raw;
    return 0;
  }

  const std::vector<QuadronPoint>& points;
  const Eigen::MatrixXd& whiten;
  const PackingLimits& limits;
  double a_scale, b_scale;
};

// Replicates usable by every point (all finite); empty unless every point has as many
// replicates and at least points + 2 are usable.
std::vector<std::size_t> usable_replicates(const std::vector<QuadronPoint>& points) {
  const std::size_t count = points.front().beta_rel_replicates.size();
  std::vector<std::size_t> out;
  for (const auto& p : points) {
    if (p.beta_rel_replicates.size() != count || p.inverse_phi_replicates.size() != count) {
      return out;
    }
  }
  for (std::size_t b = 0; b < count; ++b) {
    bool ok = true;
    for (const auto& p : points) {
      ok = ok && std::isfinite(p.beta_rel_replicates[b]) &&
           std::isfinite(p.inverse_phi_replicates[b]);
    }
    if (ok) out.push_back(b);
  }
  if (out.size() < points.size() + 2) out.clear();
  return out;
}

// L⁻¹ for the covariance over the replicates of the residuals at (a, β0); an empty matrix
// when that covariance is not positive definite.
Eigen::MatrixXd correlated_whitening(const std::vector<QuadronPoint>& points,
                                     const std::vector<std::size_t>& usable, double a, double beta0,
                                     const PackingLimits& limits) {
  const auto n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixXd r(static_cast<Eigen::Index>(usable.size()), n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const QuadronPoint& p = points[static_cast<std::size_t>(i)];
    for (std::size_t k = 0; k < usable.size(); ++k) {
      const std::size_t b = usable[k];
      r(static_cast<Eigen::Index>(k), i) =
          p.inverse_phi_replicates[b] -
          quadron_inverse_phi(p.beta_rel_replicates[b] + beta0, a, limits);
    }
  }
  const Eigen::MatrixXd centred = r.rowwise() - r.colwise().mean();
  const Eigen::MatrixXd cov =
      centred.transpose() * centred / static_cast<double>(usable.size() - 1);
  const Eigen::LLT<Eigen::MatrixXd> llt(cov);
  if (llt.info() != Eigen::Success) return {};
  const Eigen::MatrixXd l_inv = llt.matrixL().solve(Eigen::MatrixXd::Identity(n, n));
  if (!l_inv.allFinite()) return {};
  return l_inv;
}

// Effective standard deviation of each point at parameters (a, β0); all 1 (an unweighted
// fit, `weighted` false) when any point lacks an error.
std::vector<double> effective_sigma(const std::vector<QuadronPoint>& points, double a, double beta0,
                                    const PackingLimits& limits, bool* weighted) {
  std::vector<double> s(points.size());
  bool any_zero = false;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double slope = quadron_inverse_phi_dbeta(points[i].beta_rel + beta0, a, limits);
    s[i] = std::hypot(points[i].inverse_phi_stderr, slope * points[i].beta_rel_stderr);
    any_zero = any_zero || !(s[i] > 0.0) || !std::isfinite(s[i]);
  }
  if (any_zero) std::fill(s.begin(), s.end(), 1.0);
  *weighted = !any_zero;
  return s;
}

}  // namespace

std::optional<QuadronFit> fit_ideal_quadron(const std::vector<QuadronPoint>& points,
                                            const PackingLimits& limits, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<QuadronFit> {
    if (error) *error = why;
    return std::nullopt;
  };
  const std::size_t n = points.size();
  if (n < 2) return fail("ideal_quadron: needs at least two series with beta_rel");
  if (!(limits.phi_rcp > limits.phi_rlp)) return fail("ideal_quadron: needs phi_rcp > phi_rlp");
  const double c = limits.inverse_delta_phi();

  // Starting point: x_i = L⁻¹((1/φ_rlp - 1/φ̄_i)/c) = (c/a)(β_rel_i + β0).
  Eigen::MatrixXd design(static_cast<Eigen::Index>(n), 2);
  Eigen::VectorXd xs(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const double u = std::clamp((1.0 / limits.phi_rlp - points[i].inverse_phi) / c, -0.999, 0.999);
    const auto k = static_cast<Eigen::Index>(i);
    design(k, 0) = 1.0;
    design(k, 1) = points[i].beta_rel;
    xs(k) = inverse_langevin(u);
  }
  const Eigen::Vector2d line = design.colPivHouseholderQr().solve(xs);
  if (!(line(1) > 0.0)) {
    return fail(
        "ideal_quadron: 1/phi_mean does not decrease with beta_rel; the model cannot fit these "
        "series");
  }
  double a = c / line(1);
  double beta0 = line(0) / line(1);

  const double a_scale = a;
  double spread = 0.0;
  for (const auto& p : points) spread = std::max(spread, std::abs(p.beta_rel));
  const double b_scale = std::max({std::abs(beta0), spread, 1.0});
  Eigen::VectorXd p(2);
  Eigen::MatrixXd jtj(2, 2);
  std::vector<double> sigma;
  bool weighted = false;
  const std::vector<std::size_t> usable = usable_replicates(points);
  bool correlated = !usable.empty();
  Eigen::MatrixXd whiten;
  for (int pass = 0; pass < 5; ++pass) {
    sigma = effective_sigma(points, a, beta0, limits, &weighted);
    if (correlated) {
      whiten = correlated_whitening(points, usable, a, beta0, limits);
      correlated = whiten.size() > 0;
    }
    if (!correlated) {
      whiten = Eigen::VectorXd::Map(sigma.data(), static_cast<Eigen::Index>(n))
                   .cwiseInverse()
                   .asDiagonal();
    }
    QuadronResiduals functor(points, whiten, limits, a_scale, b_scale);
    Eigen::LevenbergMarquardt<QuadronResiduals> lm(functor);
    lm.setXtol(1e-12);
    lm.setFtol(1e-14);
    lm.setMaxfev(2000);
    p << a / a_scale, beta0 / b_scale;
    lm.minimize(p);
    a = p(0) * a_scale;
    beta0 = p(1) * b_scale;
    if (!(a > 0.0) || !std::isfinite(a) || !std::isfinite(beta0)) {
      return fail("ideal_quadron: the fit diverged");
    }
    Eigen::MatrixXd j(static_cast<Eigen::Index>(n), 2);
    functor.df(p, j);
    jtj = j.transpose() * j;
  }
  QuadronFit fit;
  fit.nz_over_vg = a;
  fit.beta0 = beta0;
  fit.points = static_cast<int>(n);
  fit.dof = static_cast<int>(n) - 2;
  fit.correlated = correlated;
  weighted = weighted || correlated;
  double ss = 0.0;
  Eigen::VectorXd raw(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const double r =
        points[i].inverse_phi - quadron_inverse_phi(points[i].beta_rel + beta0, a, limits);
    ss += r * r;
    raw(static_cast<Eigen::Index>(i)) = r;
  }
  fit.chi2 = (whiten * raw).squaredNorm();
  fit.residual_rms = std::sqrt(ss / static_cast<double>(n));
  Eigen::Matrix2d cov = jtj.inverse();
  if (fit.dof > 0) cov *= weighted ? std::max(1.0, fit.chi2 / fit.dof) : fit.chi2 / fit.dof;
  fit.nz_over_vg_stderr = std::sqrt(cov(0, 0)) * a_scale;
  fit.beta0_stderr = std::sqrt(cov(1, 1)) * b_scale;
  fit.covariance_nz_beta0 = cov(0, 1) * a_scale * b_scale;
  if (!std::isfinite(fit.nz_over_vg_stderr) || !std::isfinite(fit.beta0_stderr)) {
    return fail("ideal_quadron: the parameters are not determined by these series");
  }
  return fit;
}

}  // namespace edwards::analysis
