// Order of convergence of the integrators on a smooth problem with an exact solution.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/dynamics/integrator.h"

namespace edwards {
namespace {

// Damped oscillator x'' = -w0^2 x - 2 zeta w0 x', x(0) = 1, x'(0) = 0: velocity-dependent
// force, as in the contact law.
constexpr double kW0 = 2.0;
constexpr double kZeta = 0.1;

double exact_position(double t) {
  const double wd = kW0 * std::sqrt(1.0 - kZeta * kZeta);
  return std::exp(-kZeta * kW0 * t) * (std::cos(wd * t) + kZeta * kW0 / wd * std::sin(wd * t));
}

double acceleration(double x, double v) { return -kW0 * kW0 * x - 2.0 * kZeta * kW0 * v; }

double position_error(IntegratorKind kind, double dt, double t_end, bool exact_start = true) {
  IntegratorState s;
  s.kind = kind;
  s.time_step = dt;
  s.resize(1);
  // Exact starting values of all six scaled derivatives: d^k x/dt^k from the equation itself.
  // (Starting r3..r5 at zero while a velocity-dependent force acts leaves an O(dt^2) error
  // that never decays: measured order 2.0; the world starts from free flight, where the zero
  // start is exact.)
  double derivative[6] = {1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  double scale = 1.0;
  for (std::size_t k = 0; k < 6; ++k) {
    if (k >= 2) derivative[k] = acceleration(derivative[k - 2], derivative[k - 1]);
    if (k > 0) scale *= dt / static_cast<double>(k);
    s.r[k][0] = k < 3 || exact_start ? derivative[k] * scale : 0.0;
  }
  std::vector<double> a{acceleration(1.0, 0.0)};
  std::vector<double> v(1);
  const auto steps = static_cast<int>(std::llround(t_end / dt));
  for (int k = 0; k < steps; ++k) {
    predict(s, v);
    a[0] = acceleration(s.r[0][0], v[0]);
    correct(s, a);
  }
  return std::abs(s.r[0][0] - exact_position(steps * dt));
}

double observed_order(IntegratorKind kind, double dt, bool exact_start = true) {
  const double t_end = 5.0;
  return std::log2(position_error(kind, dt, t_end, exact_start) /
                   position_error(kind, dt / 2, t_end, exact_start));
}

TEST(Integrator, Gear6ConvergesWithOrderFive) {
  // The 3/16 corrector for velocity-dependent forces gives a global order of 5
  // (docs/physics.md); measured 5.00 between dt = 0.02 and 0.01.
  const double order = observed_order(IntegratorKind::kGear6, 0.02);
  EXPECT_NEAR(order, 5.0, 0.2);
  // And it is far more accurate than Verlet at the same step.
  EXPECT_LT(position_error(IntegratorKind::kGear6, 0.01, 5.0),
            1e-3 * position_error(IntegratorKind::kVerlet, 0.01, 5.0));
}

TEST(Integrator, Gear6StartedWithZeroHigherDerivativesIsOnlySecondOrder) {
  // r3..r5 = 0 at the start while a velocity-dependent force acts: an O(dt^2) start-up error
  // that never decays (docs/convergence.md). The world starts so, exact only in free flight.
  const double order = observed_order(IntegratorKind::kGear6, 0.02, false);
  EXPECT_NEAR(order, 2.0, 0.2);
}

TEST(Integrator, VerletConvergesWithOrderTwo) {
  const double order = observed_order(IntegratorKind::kVerlet, 0.01);
  EXPECT_NEAR(order, 2.0, 0.15);
}

TEST(Integrator, Gear6IntegratesConstantAccelerationExactly) {
  // A parabola lies in the span of the Taylor predictor: free fall must be exact to round-off.
  IntegratorState s;
  s.time_step = 1e-3;
  s.resize(1);
  std::vector<double> a{-9.81};
  set_acceleration(s, a);
  std::vector<double> v(1);
  for (int k = 0; k < 1000; ++k) {
    predict(s, v);
    correct(s, a);
  }
  EXPECT_NEAR(s.r[0][0], -0.5 * 9.81 * 1.0, 1e-12);
  EXPECT_NEAR(s.r[1][0] / s.time_step, -9.81, 1e-11);
}

// Pure damping x'' = -lambda x', started exactly (x^(k) = (-lambda)^(k-1) v0): does |v| grow
// over many steps at h = lambda dt?
bool damping_grows(IntegratorKind kind, double h) {
  IntegratorState s;
  s.kind = kind;
  s.time_step = 1.0;  // so lambda = h
  s.resize(1);
  double derivative = 1.0;  // v0
  double factorial = 1.0;
  for (std::size_t k = 1; k < 6; ++k) {
    factorial *= static_cast<double>(k);
    s.r[k][0] = derivative / factorial;
    derivative *= -h;
  }
  std::vector<double> a(1);
  std::vector<double> v(1);
  for (int k = 0; k < 4000; ++k) {
    predict(s, v);
    a[0] = -h * v[0];
    correct(s, a);
    if (!(std::abs(s.r[1][0]) < 1e6)) return true;
  }
  return std::abs(s.r[1][0]) > 1.0;
}

// The smallest h = lambda dt at which the damped velocity grows: bisection between a stable
// and an unstable value.
double damping_limit(IntegratorKind kind) {
  double stable = 1e-3;
  double unstable = 4.0;
  EXPECT_FALSE(damping_grows(kind, stable));
  EXPECT_TRUE(damping_grows(kind, unstable));
  for (int k = 0; k < 40; ++k) {
    const double mid = 0.5 * (stable + unstable);
    (damping_grows(kind, mid) ? unstable : stable) = mid;
  }
  return stable;
}

TEST(Integrator, Gear6DampsStablyOnlyBelowTheLimitBuildWorldUses) {
  // build_world refuses damping rate x dt above kGear6DampingLimit = 0.164; measured 0.1650.
  EXPECT_NEAR(damping_limit(IntegratorKind::kGear6), 0.164, 0.005);
}

TEST(Integrator, VerletDampsStablyUpToOne) {
  // Velocity Verlet with the force at v + a dt: an eigenvalue reaches -1 at lambda dt = 1
  // (measured 1.0016: growth that slow needs more than 4000 steps to show).
  EXPECT_NEAR(damping_limit(IntegratorKind::kVerlet), 1.0, 0.02);
}

}  // namespace
}  // namespace edwards
