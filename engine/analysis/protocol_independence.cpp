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
                                     const PackingLimits& limits,
                                     const std::array<double, 4>& cross) {
  ProtocolComparison r;
  r.a = name_a;
  r.b = name_b;
  const Eigen::Vector2d d(a.nz_over_vg - b.nz_over_vg, a.beta0 - b.beta0);
  const Eigen::Matrix2d x = Eigen::Matrix2d::Map(cross.data()).transpose();
  const Eigen::Matrix2d c = covariance(a) + covariance(b) - x - x.transpose();
  r.nz_over_vg_difference = d(0);
  r.beta0_difference = d(1);
  r.z_nz_over_vg = d(0) / std::sqrt(c(0, 0));
  r.z_beta0 = d(1) / std::sqrt(c(1, 1));
  const double d2 = d.dot(c.ldlt().solve(d));
  r.mahalanobis = std::sqrt(std::max(d2, 0.0));
  r.p_value =
      boost::math::cdf(boost::math::complement(boost::math::chi_squared(2.0), std::max(d2, 0.0)));
  const double lo = std::max(phi_lo_a, phi_lo_b), hi = std::min(phi_hi_a, phi_hi_b);
  r.curves_overlap = hi > lo;
  if (r.curves_overlap) {
    // β_rel,A(φ) - β_rel,B(φ) = Δa x(φ)/c - Δβ0 (x(φ) is the same for both): its error is
    // gᵀ C_Δ g with g = (x/c, -1).
    for (const double phi : linspace(lo, hi, 50)) {
      const CurvePoint pa = quadron_beta_rel_curve(phi, a, limits);
      const CurvePoint pb = quadron_beta_rel_curve(phi, b, limits);
      const double xc = (pa.beta_rel + a.beta0) / a.nz_over_vg;
      const Eigen::Vector2d g(xc, -1.0);
      const double z = std::abs(pa.beta_rel - pb.beta_rel) / std::sqrt(std::max(g.dot(c * g), 0.0));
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

  // The fitted protocols together, each with its own parameters, started from its own fit.
  std::vector<std::size_t> fitted;  // indices into out.protocols
  std::vector<QuadronPoint> all;
  std::vector<std::size_t> group;
  std::vector<double> start_nz, start_beta0;
  {
    std::size_t k = 0;
    for (const auto& [name, points] : by_protocol) {
      const ProtocolFit& p = out.protocols[k];
      if (p.fit) {
        for (const auto& q : points) {
          all.push_back(q);
          group.push_back(fitted.size());
        }
        fitted.push_back(k);
        start_nz.push_back(p.fit->nz_over_vg);
        start_beta0.push_back(p.fit->beta0);
      }
      ++k;
    }
  }
  std::optional<GroupedQuadronFit> joint;
  if (fitted.size() >= 2) {
    std::string error;
    joint = fit_ideal_quadron_groups(all, group, start_nz, start_beta0, limits, &error);
    if (!joint) out.joint_error = error;
  }
  const std::size_t dim = 2 * fitted.size();
  for (std::size_t i = 0; i < fitted.size(); ++i) {
    const ProtocolFit& a = out.protocols[fitted[i]];
    for (std::size_t j = i + 1; j < fitted.size(); ++j) {
      const ProtocolFit& b = out.protocols[fitted[j]];
      if (joint) {
        const std::array<double, 4> cross = {joint->covariance[(2 * i) * dim + 2 * j],
                                             joint->covariance[(2 * i) * dim + 2 * j + 1],
                                             joint->covariance[(2 * i + 1) * dim + 2 * j],
                                             joint->covariance[(2 * i + 1) * dim + 2 * j + 1]};
        ProtocolComparison c =
            compare_protocols(a.protocol, group_fit(*joint, i), a.phi_lo, a.phi_hi, b.protocol,
                              group_fit(*joint, j), b.phi_lo, b.phi_hi, limits, cross);
        c.joint = true;
        out.comparisons.push_back(std::move(c));
      } else {
        out.comparisons.push_back(compare_protocols(a.protocol, *a.fit, a.phi_lo, a.phi_hi,
                                                    b.protocol, *b.fit, b.phi_lo, b.phi_hi,
                                                    limits));
      }
    }
  }
  return out;
}

}  // namespace edwards::analysis
