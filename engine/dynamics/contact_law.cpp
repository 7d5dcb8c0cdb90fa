#include "engine/dynamics/contact_law.h"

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

PairCoefficients pair_coefficients(const ContactMaterial& material, const PairParameters& pair) {
  PairCoefficients c;
  c.inverse_length = 1.0 / pair.characteristic_length;
  c.normal_damping = material.damping * std::sqrt(material.young_modulus * pair.normal_mass);
  c.tangential_damping = std::sqrt(material.tangential_stiffness() * pair.tangential_mass);
  return c;
}

}  // namespace edwards
