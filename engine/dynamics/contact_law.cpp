#include "engine/dynamics/contact_law.h"

#include <algorithm>
#include <cmath>

namespace edwards {

PairParameters grain_pair_parameters(double r_i, double m_i, double j_i, double r_j, double m_j,
                                     double j_j) {
  PairParameters p;
  p.characteristic_length = r_i * r_j / (r_i + r_j);
  p.normal_mass = m_i * m_j / (m_i + m_j);
  p.tangential_mass = 1.0 / (1.0 / m_i + 1.0 / m_j + r_i * r_i / j_i + r_j * r_j / j_j);
  return p;
}

PairParameters wall_pair_parameters(double r_i, double m_i, double j_i) {
  PairParameters p;
  p.characteristic_length = r_i;
  p.normal_mass = m_i;
  p.tangential_mass = 1.0 / (1.0 / m_i + r_i * r_i / j_i);
  return p;
}

namespace {
double clamp_magnitude(double value, double bound) { return std::clamp(value, -bound, bound); }
}  // namespace

ContactForce contact_force(const ContactMaterial& material, const PairParameters& pair,
                           const ContactKinematics& kinematics, double time_step,
                           ContactHistory& history) {
  const double e = material.young_modulus;
  const double l = pair.characteristic_length;
  const double h_eff = kinematics.overlap_area / l;
  const double h_eff_rate = kinematics.line_length * kinematics.normal_speed / l;
  ContactForce f;
  f.normal = std::max(e * h_eff + material.damping * std::sqrt(e * pair.normal_mass) * h_eff_rate,
                      0.0);
  const double coulomb = material.friction * f.normal;
  const double k_t = material.tangential_stiffness();
  history.spring = clamp_magnitude(
      history.spring + history.previous_tangential_speed * time_step * k_t, coulomb);
  f.tangential = clamp_magnitude(
      history.spring + kinematics.tangential_speed * std::sqrt(k_t * pair.tangential_mass),
      coulomb);
  history.previous_tangential_speed = kinematics.tangential_speed;
  return f;
}

}  // namespace edwards
