#pragma once

#include <array>
#include <span>
#include <vector>

namespace edwards {

// The two integrators of the engine (scene key `integrator`: "gear6", "verlet").
enum class IntegratorKind { kGear6, kVerlet };

// State of all moving coordinates in the scaled-derivative form of Gear's method:
// r[k][c] = q_c^(k) dt^k / k!, k = 0..5, for coordinates c = 0..3n-1 laid out as all x, then
// all y, then all angles. Verlet uses r[0..2] only (r[1] holds the half-step velocity between
// predict and correct).
struct IntegratorState {
  IntegratorKind kind = IntegratorKind::kGear6;
  double time_step = 0.0;
  std::array<std::vector<double>, 6> r;
  void resize(std::size_t coordinates);
  std::size_t size() const { return r[0].size(); }
};

// Corrector coefficients of the sixth-order Gear method for second-order equations whose
// forces depend on velocity (3/16; it is 3/20 for position-only forces), Gear (1966/1971).
inline constexpr std::array<double, 6> kGear6Corrector = {3.0 / 16.0,  251.0 / 360.0, 1.0,
                                                          11.0 / 18.0, 1.0 / 6.0,     1.0 / 60.0};

// Advances the state by one step before the forces are known: Taylor predictor for Gear, the
// position and half-step velocity update for velocity Verlet. Writes into `velocity` the
// velocities the forces are evaluated with.
void predict(IntegratorState& state, std::span<double> velocity);
// The same for the coordinates [begin, end) only (each coordinate is advanced on its own, so
// parts of the state can be advanced by different threads with the same result).
void predict(IntegratorState& state, std::span<double> velocity, std::size_t begin,
             std::size_t end);

// Corrects the predicted state with the accelerations evaluated at the predicted state.
void correct(IntegratorState& state, std::span<const double> acceleration);
void correct(IntegratorState& state, std::span<const double> acceleration, std::size_t begin,
             std::size_t end);

// Sets the second derivative from accelerations (used once at the start).
void set_acceleration(IntegratorState& state, std::span<const double> acceleration);

}  // namespace edwards
