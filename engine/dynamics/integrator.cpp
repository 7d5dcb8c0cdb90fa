#include "engine/dynamics/integrator.h"

namespace edwards {

void IntegratorState::resize(std::size_t coordinates) {
  for (auto& rk : r) rk.assign(coordinates, 0.0);
}

namespace {

void gear6_predict(IntegratorState& s, std::span<double> velocity, std::size_t begin,
                   std::size_t n) {
  double* r0 = s.r[0].data();
  double* r1 = s.r[1].data();
  double* r2 = s.r[2].data();
  double* r3 = s.r[3].data();
  double* r4 = s.r[4].data();
  const double* r5 = s.r[5].data();
  const double inv_dt = 1.0 / s.time_step;
  for (std::size_t c = begin; c < n; ++c) {
    r0[c] += r1[c] + r2[c] + r3[c] + r4[c] + r5[c];
    r1[c] += 2.0 * r2[c] + 3.0 * r3[c] + 4.0 * r4[c] + 5.0 * r5[c];
    r2[c] += 3.0 * r3[c] + 6.0 * r4[c] + 10.0 * r5[c];
    r3[c] += 4.0 * r4[c] + 10.0 * r5[c];
    r4[c] += 5.0 * r5[c];
    velocity[c] = r1[c] * inv_dt;
  }
}

void gear6_correct(IntegratorState& s, std::span<const double> acceleration, std::size_t begin,
                   std::size_t n) {
  const double half_dt2 = 0.5 * s.time_step * s.time_step;
  for (std::size_t c = begin; c < n; ++c) {
    const double delta = acceleration[c] * half_dt2 - s.r[2][c];
    for (std::size_t k = 0; k < 6; ++k) s.r[k][c] += kGear6Corrector[k] * delta;
  }
}

void verlet_predict(IntegratorState& s, std::span<double> velocity, std::size_t begin,
                    std::size_t n) {
  const double inv_dt = 1.0 / s.time_step;
  double* r0 = s.r[0].data();
  double* r1 = s.r[1].data();
  const double* r2 = s.r[2].data();
  for (std::size_t c = begin; c < n; ++c) {
    r0[c] += r1[c] + r2[c];  // x + v dt + a dt^2 / 2
    r1[c] += r2[c];          // half-step velocity times dt
    // Velocity-dependent forces see the full-step estimate v + a dt.
    velocity[c] = (r1[c] + r2[c]) * inv_dt;
  }
}

void verlet_correct(IntegratorState& s, std::span<const double> acceleration, std::size_t begin,
                    std::size_t n) {
  const double half_dt2 = 0.5 * s.time_step * s.time_step;
  for (std::size_t c = begin; c < n; ++c) {
    s.r[2][c] = acceleration[c] * half_dt2;
    s.r[1][c] += s.r[2][c];
  }
}

}  // namespace

void predict(IntegratorState& state, std::span<double> velocity, std::size_t begin,
             std::size_t end) {
  if (state.kind == IntegratorKind::kGear6) {
    gear6_predict(state, velocity, begin, end);
  } else {
    verlet_predict(state, velocity, begin, end);
  }
}

void predict(IntegratorState& state, std::span<double> velocity) {
  predict(state, velocity, 0, state.size());
}

void correct(IntegratorState& state, std::span<const double> acceleration, std::size_t begin,
             std::size_t end) {
  if (state.kind == IntegratorKind::kGear6) {
    gear6_correct(state, acceleration, begin, end);
  } else {
    verlet_correct(state, acceleration, begin, end);
  }
}

void correct(IntegratorState& state, std::span<const double> acceleration) {
  correct(state, acceleration, 0, state.size());
}

void set_acceleration(IntegratorState& state, std::span<const double> acceleration) {
  const double half_dt2 = 0.5 * state.time_step * state.time_step;
  for (std::size_t c = 0; c < state.size(); ++c) state.r[2][c] = acceleration[c] * half_dt2;
}

}  // namespace edwards
