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

// Whitened residuals W (1/φ̄_i - model) in scaled parameters p = (a_g/a_scale_g, β0_g/b_scale_g)
// for each group g, point i using its group's pair; W = diag(1/σ_i) for independent points,
// L⁻¹ (C = L Lᵀ) for correlated ones.
struct QuadronResiduals : Eigen::DenseFunctor<double> {
  QuadronResiduals(const std::vector<QuadronPoint>& pts, const std::vector<std::size_t>& grp,
                   const Eigen::MatrixXd& w, const PackingLimits& lim,
                   const std::vector<double>& a_s, const std::vector<double>& b_s)
      : Eigen::DenseFunctor<double>(static_cast<int>(2 * a_s.size()), static_cast<int>(pts.size())),
        points(pts),
        group(grp),
        whiten(w),
        limits(lim),
        a_scale(a_s),
        b_scale(b_s) {}

  int operator()(const InputType& p, ValueType& r) const {
    Eigen::VectorXd raw(static_cast<Eigen::Index>(points.size()));
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::size_t g = group[i];
      const double a = p(static_cast<Eigen::Index>(2 * g)) * a_scale[g];
      const double b0 = p(static_cast<Eigen::Index>(2 * g + 1)) * b_scale[g];
      if (!(a > 0.0)) {
        r.setConstant(1e30);
        return 0;
      }
      const double model = quadron_inverse_phi(points[i].beta_rel + b0, a, limits);
      raw(static_cast<Eigen::Index>(i)) = points[i].inverse_phi - model;
    }
    r = whiten * raw;
    return 0;
  }

  int df(const InputType& p, JacobianType& j) const {
    const double c = limits.inverse_delta_phi();
    Eigen::MatrixXd raw = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(points.size()),
                                                static_cast<Eigen::Index>(2 * a_scale.size()));
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::size_t g = group[i];
      const auto col = static_cast<Eigen::Index>(2 * g);
      const double a = p(col) * a_scale[g], b0 = p(col + 1) * b_scale[g];
      const double beta = points[i].beta_rel + b0;
      const double x = beta * c / a;
      const double dmodel_dx = -c * langevin_derivative(x);
      const auto k = static_cast<Eigen::Index>(i);
      raw(k, col) = -dmodel_dx * (-x / a) * a_scale[g];
      raw(k, col + 1) = -dmodel_dx * (c / a) * b_scale[g];
    }
    j = whiten * raw;
    return 0;
  }

  const std::vector<QuadronPoint>& points;
  const std::vector<std::size_t>& group;
  const Eigen::MatrixXd& whiten;
  const PackingLimits& limits;
  const std::vector<double>& a_scale;
  const std::vector<double>& b_scale;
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

// L⁻¹ for the covariance over the replicates of the residuals at the groups' (a, β0); an
// empty matrix when that covariance is not positive definite.
Eigen::MatrixXd correlated_whitening(const std::vector<QuadronPoint>& points,
                                     const std::vector<std::size_t>& group,
                                     const std::vector<std::size_t>& usable,
                                     const std::vector<double>& a, const std::vector<double>& beta0,
                                     const PackingLimits& limits) {
  const auto n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixXd r(static_cast<Eigen::Index>(usable.size()), n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const QuadronPoint& p = points[static_cast<std::size_t>(i)];
    const std::size_t g = group[static_cast<std::size_t>(i)];
    for (std::size_t k = 0; k < usable.size(); ++k) {
      const std::size_t b = usable[k];
      r(static_cast<Eigen::Index>(k), i) =
          p.inverse_phi_replicates[b] -
          quadron_inverse_phi(p.beta_rel_replicates[b] + beta0[g], a[g], limits);
    }
  }
  const Eigen::MatrixXd centred = r.rowwise() - r.colwise().mean();
  const Eigen::MatrixXd cov =
      centred.transpose() * centred / static_cast<double>(usable.size() - 1);
  const Eigen::LLT<Eigen::MatrixXd> llt(cov);
  if (llt.info() != Eigen::Success) return {};
  Eigen::MatrixXd l_inv = llt.matrixL().solve(Eigen::MatrixXd::Identity(n, n));
  if (!l_inv.allFinite()) return {};
  return l_inv;
}

// Effective standard deviation of each point at its group's (a, β0); all 1 (an unweighted
// fit, `weighted` false) when any point lacks an error.
std::vector<double> effective_sigma(const std::vector<QuadronPoint>& points,
                                    const std::vector<std::size_t>& group,
                                    const std::vector<double>& a, const std::vector<double>& beta0,
                                    const PackingLimits& limits, bool* weighted) {
  std::vector<double> s(points.size());
  bool any_zero = false;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::size_t g = group[i];
    const double slope = quadron_inverse_phi_dbeta(points[i].beta_rel + beta0[g], a[g], limits);
    s[i] = std::hypot(points[i].inverse_phi_stderr, slope * points[i].beta_rel_stderr);
    any_zero = any_zero || !(s[i] > 0.0) || !std::isfinite(s[i]);
  }
  if (any_zero) std::fill(s.begin(), s.end(), 1.0);
  *weighted = !any_zero;
  return s;
}

// Starting point for one group: x_i = L⁻¹((1/φ_rlp - 1/φ̄_i)/c) = (c/a)(β_rel_i + β0) is a
// straight line in β_rel; false when it does not rise.
bool starting_point(const std::vector<QuadronPoint>& points, const PackingLimits& limits, double* a,
                    double* beta0) {
  const double c = limits.inverse_delta_phi();
  const std::size_t n = points.size();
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
  if (!(line(1) > 0.0)) return false;
  *a = c / line(1);
  *beta0 = line(0) / line(1);
  return true;
}

}  // namespace

std::optional<GroupedQuadronFit> fit_ideal_quadron_groups(const std::vector<QuadronPoint>& points,
                                                          const std::vector<std::size_t>& group,
                                                          const std::vector<double>& start_nz,
                                                          const std::vector<double>& start_beta0,
                                                          const PackingLimits& limits,
                                                          std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<GroupedQuadronFit> {
    if (error) *error = why;
    return std::nullopt;
  };
  const std::size_t n = points.size();
  const std::size_t groups = start_nz.size();
  if (group.size() != n || start_beta0.size() != groups || groups == 0) {
    return fail("ideal_quadron: a group and a starting point for every point and group");
  }
  std::vector<double> a = start_nz, beta0 = start_beta0;
  std::vector<double> a_scale = a, b_scale(groups, 1.0);
  std::vector<std::size_t> in_group(groups, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (group[i] >= groups) return fail("ideal_quadron: a point's group has no starting point");
    ++in_group[group[i]];
    b_scale[group[i]] = std::max(b_scale[group[i]], std::abs(points[i].beta_rel));
  }
  for (std::size_t g = 0; g < groups; ++g) {
    if (in_group[g] < 2) return fail("ideal_quadron: needs at least two series per group");
    b_scale[g] = std::max(b_scale[g], std::abs(beta0[g]));
  }
  const auto params = static_cast<Eigen::Index>(2 * groups);
  Eigen::VectorXd p(params);
  Eigen::MatrixXd jtj(params, params);
  std::vector<double> sigma;
  bool weighted = false;
  const std::vector<std::size_t> usable = usable_replicates(points);
  bool correlated = !usable.empty();
  Eigen::MatrixXd whiten;
  for (int pass = 0; pass < 5; ++pass) {
    sigma = effective_sigma(points, group, a, beta0, limits, &weighted);
    if (correlated) {
      whiten = correlated_whitening(points, group, usable, a, beta0, limits);
      correlated = whiten.size() > 0;
    }
    if (!correlated) {
      whiten = Eigen::VectorXd::Map(sigma.data(), static_cast<Eigen::Index>(n))
                   .cwiseInverse()
                   .asDiagonal();
    }
    QuadronResiduals functor(points, group, whiten, limits, a_scale, b_scale);
    Eigen::LevenbergMarquardt<QuadronResiduals> lm(functor);
    lm.setXtol(1e-12);
    lm.setFtol(1e-14);
    lm.setMaxfev(2000);
    for (std::size_t g = 0; g < groups; ++g) {
      p(static_cast<Eigen::Index>(2 * g)) = a[g] / a_scale[g];
      p(static_cast<Eigen::Index>(2 * g + 1)) = beta0[g] / b_scale[g];
    }
    lm.minimize(p);
    for (std::size_t g = 0; g < groups; ++g) {
      a[g] = p(static_cast<Eigen::Index>(2 * g)) * a_scale[g];
      beta0[g] = p(static_cast<Eigen::Index>(2 * g + 1)) * b_scale[g];
      if (!(a[g] > 0.0) || !std::isfinite(a[g]) || !std::isfinite(beta0[g])) {
        return fail("ideal_quadron: the fit diverged");
      }
    }
    Eigen::MatrixXd j(static_cast<Eigen::Index>(n), params);
    functor.df(p, j);
    jtj = j.transpose() * j;
  }
  GroupedQuadronFit fit;
  fit.nz_over_vg = a;
  fit.beta0 = beta0;
  fit.points = static_cast<int>(n);
  fit.dof = static_cast<int>(n) - static_cast<int>(params);
  fit.correlated = correlated;
  weighted = weighted || correlated;
  double ss = 0.0;
  Eigen::VectorXd raw(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t g = group[i];
    const double r =
        points[i].inverse_phi - quadron_inverse_phi(points[i].beta_rel + beta0[g], a[g], limits);
    ss += r * r;
    raw(static_cast<Eigen::Index>(i)) = r;
  }
  fit.chi2 = (whiten * raw).squaredNorm();
  fit.residual_rms = std::sqrt(ss / static_cast<double>(n));
  Eigen::MatrixXd cov = jtj.inverse();
  if (fit.dof > 0) cov *= weighted ? std::max(1.0, fit.chi2 / fit.dof) : fit.chi2 / fit.dof;
  std::vector<double> scale(2 * groups);
  for (std::size_t g = 0; g < groups; ++g) {
    scale[2 * g] = a_scale[g];
    scale[2 * g + 1] = b_scale[g];
  }
  fit.covariance.resize(4 * groups * groups);
  for (std::size_t r = 0; r < 2 * groups; ++r) {
    for (std::size_t c = 0; c < 2 * groups; ++c) {
      fit.covariance[r * 2 * groups + c] =
          cov(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) * scale[r] * scale[c];
    }
  }
  for (std::size_t k = 0; k < 2 * groups; ++k) {
    if (!std::isfinite(fit.covariance[k * 2 * groups + k])) {
      return fail("ideal_quadron: the parameters are not determined by these series");
    }
  }
  return fit;
}

std::optional<QuadronFit> fit_ideal_quadron(const std::vector<QuadronPoint>& points,
                                            const PackingLimits& limits, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<QuadronFit> {
    if (error) *error = why;
    return std::nullopt;
  };
  if (points.size() < 2) return fail("ideal_quadron: needs at least two series with beta_rel");
  if (!(limits.phi_rcp > limits.phi_rlp)) return fail("ideal_quadron: needs phi_rcp > phi_rlp");
  double a = 0.0, beta0 = 0.0;
  if (!starting_point(points, limits, &a, &beta0)) {
    return fail(
        "ideal_quadron: 1/phi_mean does not decrease with beta_rel; the model cannot fit these "
        "series");
  }
  const std::vector<std::size_t> one_group(points.size(), 0);
  const auto g = fit_ideal_quadron_groups(points, one_group, {a}, {beta0}, limits, error);
  if (!g) return std::nullopt;
  return group_fit(*g, 0);
}

QuadronFit group_fit(const GroupedQuadronFit& g, std::size_t k) {
  const std::size_t dim = 2 * g.nz_over_vg.size();
  const auto cov = [&](std::size_t r, std::size_t c) { return g.covariance[r * dim + c]; };
  QuadronFit fit;
  fit.nz_over_vg = g.nz_over_vg[k];
  fit.beta0 = g.beta0[k];
  fit.nz_over_vg_stderr = std::sqrt(cov(2 * k, 2 * k));
  fit.beta0_stderr = std::sqrt(cov(2 * k + 1, 2 * k + 1));
  fit.covariance_nz_beta0 = cov(2 * k, 2 * k + 1);
  fit.residual_rms = g.residual_rms;
  fit.chi2 = g.chi2;
  fit.dof = g.dof;
  fit.points = g.points;
  fit.correlated = g.correlated;
  return fit;
}

}  // namespace edwards::analysis
