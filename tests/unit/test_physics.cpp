// The engine against exact results of its own model (docs/physics.md, "Decisions" and its
// consequences).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <tuple>

#include "engine/dynamics/world.h"
#include "engine/geometry/polygon.h"

namespace edwards {
namespace {

constexpr double kPi = std::numbers::pi;

WorldConfig config(double young_modulus, double friction, double damping, double dt) {
  WorldConfig c;
  c.material = ContactMaterial{young_modulus, friction, damping};
  c.density = 1.0;
  c.time_step = dt;
  return c;
}

// --- Restitution of a decagon dropped flat on the floor ---------------------------------------

// The exact 1D equation of motion of a decagon (circumradius r, edge s) sinking flat into a wall
// by depth d: A(d) = s d + d^2 cot 36deg, L(d) = s + 2 d cot 36deg, l = r, m_perp = m:
//   m d'' = -max(E A / r + gamma sqrt(E m) L d' / r, 0).
// Integrated with classical RK4 at 1/200000 of the contact time, independently of the engine.
double exact_restitution(double e, double gamma, double r, double v0) {
  const double s = 2.0 * r * std::sin(kPi / 10.0);
  const double cot36 = 1.0 / std::tan(kPi / 5.0);
  const double m = polygon_area(regular_polygon(10, r));  // density 1
  auto accel = [&](double d, double dd) {
    const double area = s * d + d * d * cot36;
    const double line = s + 2.0 * d * cot36;
    return -std::max(e * area / r + gamma * std::sqrt(e * m) * line * dd / r, 0.0) / m;
  };
  const double t_c = kPi * std::sqrt(m * r / (e * s));
  const double h = t_c / 200000.0;
  double d = 0.0;
  double dd = v0;
  for (int k = 0; k < 10000000; ++k) {
    const double k1x = dd, k1v = accel(d, dd);
    const double k2x = dd + 0.5 * h * k1v, k2v = accel(d + 0.5 * h * k1x, dd + 0.5 * h * k1v);
    const double k3x = dd + 0.5 * h * k2v, k3v = accel(d + 0.5 * h * k2x, dd + 0.5 * h * k2v);
    const double k4x = dd + h * k3v, k4v = accel(d + h * k3x, dd + h * k3v);
    const double d_next = d + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double dd_next = dd + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (d_next <= 0.0 && k > 0) return -dd_next / v0;  // left the wall; free flight after
    d = d_next;
    dd = dd_next;
  }
  ADD_FAILURE() << "the exact solution never separated";
  return 0.0;
}

struct Drop {
  double restitution = 0.0;
  double steps_per_contact = 0.0;
};

Drop simulated_restitution(double e, double r, double v0, double steps_per_contact,
                           IntegratorKind integrator) {
  // Probe world for the contact time, then the real one with the wanted resolution.
  World probe(config(e, 0.6, 0.5, 1.0));
  probe.add_wall({-1.0, -0.05}, {1.0, 0.0});
  probe.add_regular_shape(10, r);
  const double t_c = probe.shortest_contact_time().seconds;
  WorldConfig c = config(e, 0.6, 0.5, t_c / steps_per_contact);
  c.integrator = integrator;
  World w(c);
  w.add_wall({-1.0, -0.05}, {1.0, 0.0});
  const int shape = w.add_regular_shape(10, r);
  const double bottom = r * std::sin(2.0 * kPi / 5.0);  // angle 0: an edge faces down
  w.add_body(shape, {0.0, bottom + 3.5 * v0 * c.time_step}, 0.0, {0.0, -v0}, 0.0);
  bool touched = false;
  for (int k = 0; k < 100000; ++k) {
    w.step({0.0, 0.0});
    const bool touching = w.touching_contact_count() > 0;
    touched |= touching;
    if (touched && !touching && w.velocity(0).y > 0.0) break;
  }
  EXPECT_TRUE(touched);
  EXPECT_NEAR(w.angle(0), 0.0, 1e-12) << "a symmetric drop must not turn the grain";
  EXPECT_NEAR(w.velocity(0).x, 0.0, 1e-12);
  return Drop{w.velocity(0).y / v0, steps_per_contact};
}

class RestitutionTest : public ::testing::TestWithParam<std::tuple<double, double, double>> {};

TEST_P(RestitutionTest, MatchesTheExactSolutionOfTheForceLaw) {
  const auto [e, r, v0] = GetParam();
  const double exact = exact_restitution(e, 0.5, r, v0);
  // Gear at 100 steps per contact: the onset of the contact between two steps limits the
  // accuracy to about 1e-4 relative (measured); 1e-3 leaves a margin for every case here.
  const Drop gear = simulated_restitution(e, r, v0, 100.0, IntegratorKind::kGear6);
  EXPECT_NEAR(gear.restitution, exact, 1e-3 * exact) << "E=" << e << " r=" << r << " v0=" << v0;
  // Verlet is only second order: 1e-2 at the same resolution.
  const Drop verlet = simulated_restitution(e, r, v0, 100.0, IntegratorKind::kVerlet);
  EXPECT_NEAR(verlet.restitution, exact, 1e-2 * exact);
  EXPECT_GT(exact, 0.3);
  EXPECT_LT(exact, 0.8);
}

INSTANTIATE_TEST_SUITE_P(
    PaperAndStiffAndScaled, RestitutionTest,
    ::testing::Values(std::make_tuple(1000.0, 0.009, 0.1),    // the paper's grain
                      std::make_tuple(1000.0, 0.009, 2.0),    // a fast impact
                      std::make_tuple(1e5, 0.009, 0.1),       // E raised 100x
                      std::make_tuple(1e7, 0.009, 0.1),       // E raised 10000x
                      std::make_tuple(1000.0, 0.0009, 0.01),  // grain 10x smaller
                      std::make_tuple(1000.0, 0.09, 0.3)));   // grain 10x larger

// --- Friction on an incline (tilted gravity) -----------------------------------------------

struct Slide {
  double displacement = 0.0;
  double acceleration = 0.0;
  double tilt = 0.0;
};

Slide square_on_incline(double tan_theta) {
  const double mu = 0.6;
  World w(config(1000.0, mu, 0.5, 2e-5));
  w.add_wall({-50.0, -0.05}, {50.0, 0.0});
  const double r = 0.01;
  const int shape = w.add_regular_shape(4, r);
  const double half = r * std::sqrt(0.5);
  const double theta = std::atan(tan_theta);
  // Settle under normal gravity first, then tilt it.
  w.add_body(shape, {0.0, half}, kPi / 4, {0.0, 0.0}, 0.0);
  for (int k = 0; k < 25000; ++k) w.step({0.0, -9.81});
  const Vec2 g{9.81 * std::sin(theta), -9.81 * std::cos(theta)};
  const double x0 = w.position(0).x;
  for (int k = 0; k < 25000; ++k) w.step(g);  // transient
  const double v1 = w.velocity(0).x;
  const double t1 = w.time();
  for (int k = 0; k < 25000; ++k) w.step(g);
  Slide s;
  s.displacement = w.position(0).x - x0;
  s.acceleration = (w.velocity(0).x - v1) / (w.time() - t1);
  s.tilt = w.angle(0) - kPi / 4;
  return s;
}

TEST(Friction, SquareSticksBelowTheCoulombAngle) {
  const Slide s = square_on_incline(0.4);  // tan theta < mu = 0.6
  // The Cundall-Strack spring stretches by m g sin(theta) / (2/7 E) ~ 3e-6 m and holds.
  EXPECT_LT(std::abs(s.displacement), 2e-5);
  EXPECT_LT(std::abs(s.acceleration), 1e-3);
}

TEST(Friction, SquareSlidesWithTheCoulombAcceleration) {
  const double tan_theta = 0.9;
  const Slide s = square_on_incline(tan_theta);
  const double theta = std::atan(tan_theta);
  const double expected = 9.81 * (std::sin(theta) - 0.6 * std::cos(theta));
  // Steady sliding: normal force m g cos(theta), friction mu times it. The square rides slightly
  // tilted (the contact point is the chord's midpoint), which does not change the force balance.
  EXPECT_NEAR(s.acceleration, expected, 5e-3 * expected);
  EXPECT_LT(std::abs(s.tilt), 0.2);
}

// --- Conservation in an elastic, frictionless, off-centre collision -------------------------

struct Invariants {
  Vec2 momentum;
  double angular_momentum = 0.0;  // about the origin
  double kinetic_energy = 0.0;
};

Invariants invariants(const World& w) {
  Invariants inv;
  for (int i = 0; i < w.body_count(); ++i) {
    const double m = w.shape(i).mass;
    inv.momentum += m * w.velocity(i);
    inv.angular_momentum +=
        m * cross(w.position(i), w.velocity(i)) + w.shape(i).inertia * w.angular_velocity(i);
  }
  inv.kinetic_energy = w.kinetic_energy();
  return inv;
}

Invariants collide_spinning_decagons(double dt, Invariants& before) {
  World w(config(1000.0, 0.0, 0.0, dt));
  const int big = w.add_regular_shape(10, 0.009);
  const int small = w.add_regular_shape(10, 0.00636);
  w.add_body(big, {0.0, 0.0}, 0.3, {0.5, 0.0}, 15.0);
  w.add_body(small, {0.02, 0.006}, 1.1, {-0.4, 0.05}, -25.0);
  w.step({0.0, 0.0});
  before = invariants(w);
  bool touched = false;
  for (int k = 0; k < 200000; ++k) {
    w.step({0.0, 0.0});
    touched |= w.touching_contact_count() > 0;
    if (touched && w.touching_contact_count() == 0) break;
  }
  EXPECT_TRUE(touched);
  return invariants(w);
}

TEST(Collision, SpinningDecagonsKeepMomentumAndAngularMomentum) {
  Invariants before;
  const Invariants after = collide_spinning_decagons(1e-6, before);
  const double p_scale = length(before.momentum) + 1e-5;
  EXPECT_NEAR(after.momentum.x, before.momentum.x, 1e-12 * p_scale);
  EXPECT_NEAR(after.momentum.y, before.momentum.y, 1e-12 * p_scale);
  EXPECT_NEAR(after.angular_momentum, before.angular_momentum,
              1e-8 * std::abs(before.angular_momentum));
}

TEST(Collision, SpinningDecagonsLoseAModelDefinedFractionOfEnergy) {
  // Without damping and friction the chord-normal force of a contact that rotates while loaded
  // is not a gradient (docs/physics.md), so this collision changes the kinetic energy by a
  // property of the model: KE_after / KE_before -> 0.9701725 as dt -> 0 (measured: 0.97017340,
  // 0.97017268, 0.97017255, 0.97017252 at dt = 4, 2, 1, 0.5 us). The numerical part converges.
  Invariants b1;
  Invariants b2;
  const Invariants a1 = collide_spinning_decagons(2e-6, b1);
  const Invariants a2 = collide_spinning_decagons(1e-6, b2);
  const double r1 = a1.kinetic_energy / b1.kinetic_energy;
  const double r2 = a2.kinetic_energy / b2.kinetic_energy;
  EXPECT_NEAR(r1, r2, 1e-6);
  EXPECT_NEAR(r2, 0.9701725, 1e-6);
}

// Energy change of a face-on-face impact without spin, at time step dt.
double head_on_energy_error(double dt) {
  World w(config(1000.0, 0.0, 0.0, dt));
  const int shape = w.add_regular_shape(10, 0.009);
  const double half_width = 0.009 * std::sin(2.0 * kPi / 5.0);
  // Angle pi/2 puts edges facing +x and -x (angle 0 has an edge facing -y).
  w.add_body(shape, {0.0, 0.0}, kPi / 2, {0.3, 0.0}, 0.0);
  w.add_body(shape, {2.0 * half_width + 1e-5, 0.0}, kPi / 2, {-0.3, 0.0}, 0.0);
  w.step({0.0, 0.0});
  const double before = w.kinetic_energy();
  bool touched = false;
  for (int k = 0; k < 1000000; ++k) {
    w.step({0.0, 0.0});
    touched |= w.touching_contact_count() > 0;
    if (touched && w.touching_contact_count() == 0) break;
  }
  EXPECT_TRUE(touched);
  EXPECT_NEAR(w.angular_velocity(0), 0.0, 1e-9);
  return w.kinetic_energy() / before - 1.0;
}

TEST(Collision, HeadOnImpactWithoutRotationKeepsEnergyAsDtGoesToZero) {
  // Face on face, no spin: L depends on A alone, the force is a gradient and the energy
  // returns. The numerical error comes from the steps where the contact begins and ends:
  // measured 1.2e-6 at dt = 1e-6 s and 4.1e-9 at 2.5e-7 s (about dt^4).
  EXPECT_LT(std::abs(head_on_energy_error(1e-6)), 5e-6);
  EXPECT_LT(std::abs(head_on_energy_error(2.5e-7)), 2e-8);
}

// --- A column of grains carries its weight --------------------------------------------------

TEST(Column, TwentyGrainsRestOnTheFloorWithTheirWholeWeight) {
  WorldConfig c = config(1000.0, 0.6, 0.5, 5e-5);
  c.integrator = IntegratorKind::kVerlet;  // gear6 at 5e-5 is unstable here (docs/convergence.md)
  World w(c);
  const double r = 0.009;
  const double width = 2.0 * r + 0.002;
  w.add_wall({-0.05, -0.05}, {width + 0.05, 0.0});
  w.add_wall({-0.05, 0.0}, {0.0, 2.0});
  w.add_wall({width, 0.0}, {width + 0.05, 2.0});
  const int shape = w.add_regular_shape(10, r);
  const double half_height = r * std::sin(2.0 * kPi / 5.0);
  for (int k = 0; k < 20; ++k) {
    w.add_body(shape, {0.5 * width, half_height + k * (2.0 * half_height + 0.001)}, 0.0, {}, 0.0);
  }
  for (int k = 0; k < 160000; ++k) w.step({0.0, -9.81});
  // At rest (the column rocks slightly, a model effect, and that decays).
  EXPECT_LT(w.kinetic_energy(), 1e-10);
  const double weight = 20.0 * w.shape(0).mass * 9.81;
  double wall_force_y = 0.0;
  const auto n = static_cast<std::uint32_t>(w.body_count());
  for (std::size_t k = 0; k < w.contacts().size(); ++k) {
    const ContactRecord& contact = w.contacts()[k];
    const ContactOutput& o = w.contact_outputs()[k];
    if (!contact.touching || contact.pair.j < n) continue;
    // The force on the grain i is -F_perp n - F_par t; the walls carry the opposite.
    const Vec2 t = perp(o.normal);
    wall_force_y += (o.force.normal * o.normal + o.force.tangential * t).y;
  }
  // Static equilibrium: the walls carry the whole weight; the residual motion bounds the error.
  EXPECT_NEAR(-wall_force_y, weight, 1e-4 * weight);
  // The bottom grain is pressed deepest.
  EXPECT_LT(w.position(0).y, half_height);
}

// --- Near-parallel edges sliding along each other -------------------------------------------

TEST(Contact, NearParallelEdgesSlideSmoothly) {
  World w(config(1000.0, 0.3, 0.5, 2e-5));
  w.add_wall({-5.0, -0.05}, {5.0, 0.0});
  const int square = w.add_regular_shape(4, 0.01);
  const double half = 0.01 * std::sqrt(0.5);
  w.add_body(square, {0.0, half}, kPi / 4, {}, 0.0);
  w.add_body(square, {0.003, 3.0 * half - 1e-6}, kPi / 4 + 1e-9, {0.05, 0.0}, 0.0);
  double previous_normal_y = 1.0;
  for (int k = 0; k < 5000; ++k) {
    w.step({0.0, -9.81});
    for (std::size_t r = 0; r < w.contacts().size(); ++r) {
      const ContactRecord& c = w.contacts()[r];
      const ContactOutput& o = w.contact_outputs()[r];
      if (!c.touching || c.pair.j != 1) continue;
      ASSERT_TRUE(std::isfinite(o.force.normal));
      EXPECT_GT(std::abs(o.normal.y), 0.999);
      EXPECT_GT(o.normal.y * previous_normal_y, 0.0) << "the normal flipped at step " << k;
      previous_normal_y = o.normal.y;
    }
  }
  EXPECT_GT(w.position(1).x, 0.003);
}

// --- Instability is an error, never NaN -----------------------------------------------------

TEST(Stability, ViolentImpactStopsWithAnErrorNamingTheGrains) {
  World w(config(1000.0, 0.6, 0.5, 5e-5));
  const int shape = w.add_regular_shape(10, 0.009);
  w.add_body(shape, {0.0, 0.0}, 0.0, {200.0, 0.0}, 0.0);
  w.add_body(shape, {0.05, 0.0}, 0.0, {-200.0, 0.0}, 0.0);
  try {
    for (int k = 0; k < 1000; ++k) w.step({0.0, 0.0});
    FAIL() << "expected a SimulationError";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("grain 0 and grain 1"), std::string::npos) << e.what();
  }
}

TEST(Stability, NonFiniteStateStopsWithAnError) {
  World w(config(1000.0, 0.6, 0.5, 5e-5));
  const int shape = w.add_regular_shape(10, 0.009);
  w.add_body(shape, {0.0, 0.0}, 0.0, {std::numeric_limits<double>::quiet_NaN(), 0.0}, 0.0);
  EXPECT_THROW(w.step({0.0, -9.81}), SimulationError);
}

}  // namespace
}  // namespace edwards
