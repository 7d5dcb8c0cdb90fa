#include "engine/analysis/protocol_independence.h"

#include <Eigen/Dense>
#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>

#include "engine/analysis/kde.h"
#include "engine/analysis/langevin.h"

namespace edwards::analysis {

namespace {
Eigen::Matrix2d covariance(const QuadronFit& f) {
  Eigen::Matrix2d c;
  c << f.nz_over_vg_stderr * f.nz_over_vg_stderr, f.covariance_nz_beta0, f.covariance_nz_beta0,
      f.beta0_stderr * f.beta0_stderr;
  return c;
}
}  // namespace

CurvePoint quadron_beta_rel_curve(double phi, const QuadronFit& fit, const PackingLimits& limits) {
  const double c = limits.inverse_delta_phi();
  const double u = std::clamp((1.0 / limits.phi_rlp - 1.0 / phi) / c, -1.0 + 1e-12, 1.0 - 1e-12);
  const double x = inverse_langevin(u);
  CurvePoint p;
  p.beta_rel = fit.nz_over_vg * x / c - fit.beta0;
  const Eigen::Vector2d g(x / c, -1.0);
  p.stderr_ = std::sqrt(std::max(g.dot(covariance(fit) * g), 0.0));
  return p;
}

ProtocolComparison compare_protocols(const std::string& name_a, const QuadronFit& a,
                                     double phi_lo_a, double phi_hi_a, const std::string& name_b,
                                     const QuadronFit& b, double phi_lo_b, double phi_hi_b,
                                     const PackingLimits& limits) {
  ProtocolComparison r;
  r.a = name_a;
  r.b = name_b;
  r.z_nz_over_vg =
      (a.nz_over_vg - b.nz_over_vg) / std::hypot(a.nz_over_vg_stderr, b.nz_over_vg_stderr);
  r.z_beta0 = (a.beta0 - b.beta0) / std::hypot(a.beta0_stderr, b.beta0_stderr);
  const Eigen::Vector2d d(a.nz_over_vg - b.nz_over_vg, a.beta0 - b.beta0);
  const Eigen::Matrix2d c = covariance(a) + covariance(b);
  const double d2 = d.dot(c.ldlt().solve(d));
  r.mahalanobis = std::sqrt(std::max(d2, 0.0));
  r.p_value =
      boost::math::cdf(boost::math::complement(boost::math::chi_squared(2.0), std::max(d2, 0.0)));
  const double lo = std::max(phi_lo_a, phi_lo_b), hi = std::min(phi_hi_a, phi_hi_b);
  r.curves_overlap = hi > lo;
  if (r.curves_overlap) {
    for (const double phi : linspace(lo, hi, 50)) {
      const CurvePoint pa = quadron_beta_rel_curve(phi, a, limits);
      const CurvePoint pb = quadron_beta_rel_curve(phi, b, limits);
      const double z = std::abs(pa.beta_rel - pb.beta_rel) / std::hypot(pa.stderr_, pb.stderr_);
      if (z > r.curve_max_z) {
        r.curve_max_z = z;
        r.curve_max_z_phi = phi;
      }
    }
  }
  return r;
}

ProtocolIndependence protocol_independence(
    const std::map<std::string, std::vector<QuadronPoint>>& by_protocol,
    const PackingLimits& limits) {
  ProtocolIndependence out;
  for (const auto& [name, points] : by_protocol) {
    ProtocolFit p;
    p.protocol = name;
    p.series = points.size();
    std::string error;
    p.fit = fit_ideal_quadron(points, limits, &error);
    if (p.fit) {
      p.phi_lo = 1e300;
      p.phi_hi = -1e300;
      for (const auto& q : points) {
        p.phi_lo = std::min(p.phi_lo, 1.0 / q.inverse_phi);
        p.phi_hi = std::max(p.phi_hi, 1.0 / q.inverse_phi);
      }
    } else {
      p.error = error;
    }
    out.protocols.push_back(std::move(p));
  }
  for (std::size_t i = 0; i < out.protocols.size(); ++i) {
    const ProtocolFit& a = out.protocols[i];
    if (!a.fit) continue;
    for (std::size_t j = i + 1; j < out.protocols.size(); ++j) {
      const ProtocolFit& b = out.protocols[j];
      if (!b.fit) continue;
      out.comparisons.push_back(compare_protocols(a.protocol, *a.fit, a.phi_lo, a.phi_hi,
                                                  b.protocol, *b.fit, b.phi_lo, b.phi_hi, limits));
    }
  }
  return out;
}

}  // namespace edwards::analysis
