#include "engine/analysis/reference_consistency.h"

#include <Eigen/Dense>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>

namespace edwards::analysis {

std::optional<ConstantOffsetTest> constant_offset_test(
    const std::vector<double>& d, const std::vector<std::vector<double>>& d_replicates,
    std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<ConstantOffsetTest> {
    if (error) *error = why;
    return std::nullopt;
  };
  const auto m = static_cast<Eigen::Index>(d.size());
  if (m == 0) return fail("no series has an estimate against both references");
  if (d_replicates.size() != d.size()) return fail("one replicate list per series is needed");
  std::size_t count = d_replicates.front().size();
  for (const auto& r : d_replicates) count = std::min(count, r.size());
  std::vector<std::size_t> usable;
  for (std::size_t b = 0; b < count; ++b) {
    bool ok = true;
    for (const auto& r : d_replicates) ok = ok && std::isfinite(r[b]);
    if (ok) usable.push_back(b);
  }
  if (usable.size() < d.size() + 2) {
    return fail("needs at least " + std::to_string(d.size() + 2) +
                " bootstrap replicates with an estimate for every series (have " +
                std::to_string(usable.size()) + ")");
  }
  Eigen::MatrixXd x(static_cast<Eigen::Index>(usable.size()), m);
  for (Eigen::Index i = 0; i < m; ++i) {
    for (std::size_t k = 0; k < usable.size(); ++k) {
      x(static_cast<Eigen::Index>(k), i) = d_replicates[static_cast<std::size_t>(i)][usable[k]];
    }
  }
  const Eigen::MatrixXd centred = x.rowwise() - x.colwise().mean();
  const Eigen::MatrixXd cov =
      centred.transpose() * centred / static_cast<double>(usable.size() - 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(cov);
  const auto& lambda = eigen.eigenvalues();
  if (!(lambda.minCoeff() > 1e-12 * lambda.maxCoeff())) {
    return fail("the bootstrap covariance of the differences is singular");
  }
  const Eigen::Map<const Eigen::VectorXd> dv(d.data(), m);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(cov);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(m);
  const Eigen::VectorXd c_inv_ones = ldlt.solve(ones);
  const double info = ones.dot(c_inv_ones);
  ConstantOffsetTest t;
  t.replicates = usable.size();
  t.offset = c_inv_ones.dot(dv) / info;
  t.offset_stderr = std::sqrt(1.0 / info);
  const Eigen::VectorXd r = dv - t.offset * ones;
  t.chi2 = r.dot(ldlt.solve(r));
  t.dof = static_cast<int>(m) - 1;
  if (t.dof > 0) {
    t.p_value = boost::math::cdf(boost::math::complement(
        boost::math::chi_squared(static_cast<double>(t.dof)), std::max(t.chi2, 0.0)));
  }
  // Each series against the constant fitted to the others, in units of the error of that
  // difference (covariance included). With strongly correlated d_i the all-series GLS
  // constant can lie outside the d_i when one of them is off, so its residuals do not
  // point at the culprit; the leave-one-out deviation does.
  double sum2 = 0.0;
  for (Eigen::Index i = 0; i < m && m > 1; ++i) {
    std::vector<Eigen::Index> rest;
    for (Eigen::Index k = 0; k < m; ++k) {
      if (k != i) rest.push_back(k);
    }
    const auto mr = static_cast<Eigen::Index>(rest.size());
    Eigen::MatrixXd c_rest(mr, mr);
    Eigen::VectorXd c_cross(mr), d_rest(mr);
    for (Eigen::Index a = 0; a < mr; ++a) {
      d_rest(a) = dv(rest[static_cast<std::size_t>(a)]);
      c_cross(a) = cov(rest[static_cast<std::size_t>(a)], i);
      for (Eigen::Index b = 0; b < mr; ++b) {
        c_rest(a, b) = cov(rest[static_cast<std::size_t>(a)], rest[static_cast<std::size_t>(b)]);
      }
    }
    const Eigen::VectorXd u = c_rest.ldlt().solve(Eigen::VectorXd::Ones(mr));
    const Eigen::VectorXd w = u / u.sum();  // c_{-i} = wᵀ d_rest
    const double var = cov(i, i) - 2.0 * w.dot(c_cross) + w.dot(c_rest * w);
    const double z = (dv(i) - w.dot(d_rest)) / std::sqrt(std::max(var, 1e-300));
    t.deviation_sigma.push_back(z);
    sum2 += z * z;
    if (std::abs(z) > t.max_deviation_sigma) {
      t.max_deviation_sigma = std::abs(z);
      t.max_deviation_index = static_cast<std::size_t>(i);
    }
  }
  if (m == 1) t.deviation_sigma.push_back(0.0);
  t.rms_deviation_sigma = std::sqrt(sum2 / static_cast<double>(m));
  return t;
}

}  // namespace edwards::analysis
