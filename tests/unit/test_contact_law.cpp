// The contact law against hand computation of the paper's formulas.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/dynamics/contact_law.h"

namespace edwards {
namespace {

ContactMaterial paper_material() { return ContactMaterial{1000.0, 0.6, 0.5}; }

TEST(ContactLaw, PairParametersFollowThePaper) {
  const PairParameters p = grain_pair_parameters(0.009, 2.0e-4, 9.0e-9, 0.006, 1.0e-4, 2.0e-9);
  EXPECT_DOUBLE_EQ(p.characteristic_length, 0.009 * 0.006 / 0.015);
  EXPECT_DOUBLE_EQ(p.normal_mass, 2.0e-4 * 1.0e-4 / 3.0e-4);
  EXPECT_DOUBLE_EQ(p.tangential_mass, 1.0 / (1 / 2.0e-4 + 1 / 1.0e-4 + 0.009 * 0.009 / 9.0e-9 +
                                             0.006 * 0.006 / 2.0e-9));
  const PairParameters w = wall_pair_parameters(0.009, 2.0e-4, 9.0e-9);
  EXPECT_DOUBLE_EQ(w.characteristic_length, 0.009);
  EXPECT_DOUBLE_EQ(w.normal_mass, 2.0e-4);
  EXPECT_DOUBLE_EQ(w.tangential_mass, 1.0 / (1 / 2.0e-4 + 0.009 * 0.009 / 9.0e-9));
}

TEST(ContactLaw, NormalForceIsElasticPlusDampingAndNeverAttractive) {
  const ContactMaterial m = paper_material();
  const PairCoefficients p = pair_coefficients(m, PairParameters{0.004, 1e-4, 3e-5});
  ContactHistory h;
  // Approaching: damping adds to the repulsion.
  ContactForce f = contact_force(m, p, ContactKinematics{2e-7, 0.005, 0.1, 0.0}, 5e-5, h);
  const double elastic = 1000.0 * 2e-7 / 0.004;
  const double damping = 0.5 * std::sqrt(1000.0 * 1e-4) * (0.005 * 0.1 / 0.004);
  EXPECT_DOUBLE_EQ(f.normal, elastic + damping);
  // Separating slowly: damping subtracts.
  f = contact_force(m, p, ContactKinematics{2e-7, 0.005, -0.0001, 0.0}, 5e-5, h);
  EXPECT_NEAR(f.normal, elastic - damping / 1000.0, 1e-15);
  // Separating fast: cut off at zero, never attractive.
  f = contact_force(m, p, ContactKinematics{2e-7, 0.005, -10.0, 0.0}, 5e-5, h);
  EXPECT_EQ(f.normal, 0.0);
  EXPECT_EQ(f.tangential, 0.0);
}

TEST(ContactLaw, CundallStrackSpringGrowsWithSlipAndIsCappedByCoulomb) {
  const ContactMaterial m = paper_material();
  const PairCoefficients p = pair_coefficients(m, PairParameters{0.004, 1e-4, 3e-5});
  const double dt = 5e-5;
  const double k_t = 2.0 / 7.0 * 1000.0;
  const ContactKinematics k{4e-6, 0.005, 0.0, 0.01};  // steady slip 1 cm/s
  const double normal = 1000.0 * 4e-6 / 0.004;        // 1 N
  ContactHistory h;
  // First step of a new contact: the spring starts at zero, the damping acts at once.
  ContactForce f = contact_force(m, p, k, dt, h);
  EXPECT_DOUBLE_EQ(h.spring, 0.0);
  EXPECT_DOUBLE_EQ(f.tangential, 0.01 * std::sqrt(k_t * 3e-5));
  // Then the spring grows by v_par(t - dt) dt k_t per step.
  f = contact_force(m, p, k, dt, h);
  EXPECT_DOUBLE_EQ(h.spring, 0.01 * dt * k_t);
  // Until it reaches mu F_perp and slides.
  for (int s = 0; s < 100000; ++s) f = contact_force(m, p, k, dt, h);
  EXPECT_DOUBLE_EQ(h.spring, 0.6 * normal);
  EXPECT_DOUBLE_EQ(f.tangential, 0.6 * normal);
  // Reversed slip: the sign follows, the magnitude stays capped.
  const ContactKinematics back{4e-6, 0.005, 0.0, -0.01};
  for (int s = 0; s < 100000; ++s) f = contact_force(m, p, back, dt, h);
  EXPECT_DOUBLE_EQ(f.tangential, -0.6 * normal);
}

}  // namespace
}  // namespace edwards
