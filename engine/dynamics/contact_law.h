#pragma once

#include <algorithm>

namespace edwards {

// Material constants of the contact law, derived once from the scene's material.
struct ContactMaterial {
  double young_modulus = 1000.0;  // E, N/m (2D)
  double friction = 0.6;          // mu
  double damping = 0.5;           // gamma
  double tangential_stiffness() const { return (2.0 / 7.0) * young_modulus; }
};

// The per-pair constants of the paper: characteristic length l = r_i r_j / (r_i + r_j),
// reduced mass m_perp = m_i m_j / (m_i + m_j) and reduced tangential mass
// m_par = 1 / (1/m_i + 1/m_j + r_i^2/J_i + r_j^2/J_j); r is the circumradius.
struct PairParameters {
  double characteristic_length = 0.0;  // l
  double normal_mass = 0.0;            // m_perp
  double tangential_mass = 0.0;        // m_par
};

PairParameters grain_pair_parameters(double r_i, double m_i, double j_i, double r_j, double m_j,
                                     double j_j);

// A wall is a fixed rectangle of infinite mass (docs/physics.md, decision 6): l = r_i, m_perp =
// m_i, m_par = 1 / (1/m_i + r_i^2/J_i).
PairParameters wall_pair_parameters(double r_i, double m_i, double j_i);

// What the contact law needs of a pair, computed once when the pair becomes a candidate:
// 1/l, the normal dashpot gamma sqrt(E m_perp) and the tangential one sqrt((2/7) E m_par).
struct PairCoefficients {
  double inverse_length = 0.0;
  double normal_damping = 0.0;
  double tangential_damping = 0.0;
};

PairCoefficients pair_coefficients(const ContactMaterial& material, const PairParameters& pair);

// History of one contact: the Cundall-Strack spring F* and the tangential speed of the last
// step. Both start at zero when the contact appears and are forgotten when it ends.
struct ContactHistory {
  double spring = 0.0;
  double previous_tangential_speed = 0.0;
};

// Kinematics of a contact at the current step.
struct ContactKinematics {
  double overlap_area = 0.0;      // A
  double line_length = 0.0;       // L = |c2 - c1|
  double normal_speed = 0.0;      // approach speed of i towards j along n at the contact point
  double tangential_speed = 0.0;  // v_par = (v_i(s) - v_j(s)) . t
};

struct ContactForce {
  double normal = 0.0;      // F_perp >= 0, pushes the bodies apart along n
  double tangential = 0.0;  // F_par, acts on i as -F_par t and on j as +F_par t
};

// The contact law of the paper, eqs. (normalforce), (forcecsspring) and (cundalstrack):
//   h_eff = A / l,  dh_eff/dt = L v_n / l  (docs/physics.md, decision 7),
//   F_perp = max(E h_eff + gamma sqrt(E m_perp) dh_eff/dt, 0),
//   F*(t)  = clamp(F*(t - dt) + v_par(t - dt) dt (2/7) E, +-mu F_perp(t)),
//   F_par  = clamp(F*(t) + v_par sqrt((2/7) E m_par), +-mu F_perp(t)).
// Updates `history` for the next step. Inline: the contact pass calls it for every touching
// contact, and a call there costs a third of its work in spills.
inline ContactForce contact_force(const ContactMaterial& material, const PairCoefficients& pair,
                                  const ContactKinematics& kinematics, double time_step,
                                  ContactHistory& history) {
  const auto clamp_magnitude = [](double value, double bound) {
    return std::clamp(value, -bound, bound);
  };
  const double h_eff = kinematics.overlap_area * pair.inverse_length;
  const double h_eff_rate = kinematics.line_length * kinematics.normal_speed * pair.inverse_length;
  ContactForce f;
  f.normal = std::max(material.young_modulus * h_eff + pair.normal_damping * h_eff_rate, 0.0);
  const double coulomb = material.friction * f.normal;
  const double k_t = material.tangential_stiffness();
  history.spring = clamp_magnitude(
      history.spring + history.previous_tangential_speed * time_step * k_t, coulomb);
  f.tangential = clamp_magnitude(
      history.spring + kinematics.tangential_speed * pair.tangential_damping, coulomb);
  history.previous_tangential_speed = kinematics.tangential_speed;
  return f;
}

}  // namespace edwards
