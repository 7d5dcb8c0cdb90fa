#include "engine/experiment/tapping.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/experiment/build_world.h"
#include "engine/experiment/measurement.h"
#include "engine/experiment/protocol.h"

namespace edwards {

namespace {
constexpr double kNoPhi = std::numeric_limits<double>::quiet_NaN();

std::int64_t steps_in(double seconds, double dt) {
  return std::max<std::int64_t>(1, std::llround(seconds / dt));
}
}  // namespace

TappingRun::TappingRun(const Scene& scene, World& world)
    : scene_(scene), world_(world), square_(test_volume_of(scene)), last_check_phi_(kNoPhi) {
  if (scene.protocol.kind == ProtocolKind::kNone) {
    throw SceneError("protocol.kind", "a tapping run needs negative_g or rotating_g");
  }
  if (!(square_.size > 0.0)) {
    throw SceneError("measure.test_volume",
                     "the box is too narrow for the default test square; give one");
  }
  for (int i = 0; i < world.body_count(); ++i) total_mass_ += world.shape(i).mass;
  const double dt = scene.time_step;
  excitation_steps_ = steps_in(excitation_duration(scene.protocol), dt);
  period_steps_ = steps_in(tap_period(scene.protocol), dt);
  const std::int64_t relaxation = std::max<std::int64_t>(1, period_steps_ - excitation_steps_);
  window_steps_ = std::min(steps_in(scene.protocol.rest_window, dt), relaxation);
  preparation_steps_ = steps_in(scene.protocol.preparation_time, dt);
  end_steps_ = scene.protocol.max_relaxation
                   ? excitation_steps_ + steps_in(*scene.protocol.max_relaxation, dt)
                   : period_steps_;
}

double TappingRun::phi_now() const { return measure_volume_fraction(world_, square_).phi; }

bool TappingRun::at_rest(double phi_now_value, double phi_before) const {
  if (!std::isfinite(phi_before)) return false;
  const double rms_speed = std::sqrt(2.0 * world_.kinetic_energy() / total_mass_);
  return std::abs(phi_now_value - phi_before) < scene_.protocol.rest_phi_tolerance &&
         rms_speed < scene_.protocol.rest_speed;
}

TapRecord TappingRun::measure() const {
  TapRecord r;
  r.tap = taps_done_ + 1;
  const VolumeFraction phi = measure_volume_fraction(world_, square_);
  r.phi = phi.phi;
  r.phi_left = phi.phi_left;
  r.phi_right = phi.phi_right;
  r.kinetic_energy = world_.kinetic_energy();
  r.at_rest = at_rest(phi.phi, last_check_phi_);
  if (scene_.measure.stress) r.stress = measure_stress(world_, square_);
  if (scene_.measure.segregation) r.segregation = measure_segregation(world_);
  r.time = world_.time();
  r.steps = world_.step_count();
  r.relaxation_time = static_cast<double>(phase_step_ - excitation_steps_) * scene_.time_step;
  return r;
}

Checkpoint TappingRun::checkpoint() const {
  Checkpoint c;
  c.world = world_.snapshot();
  c.taps_done = taps_done_;
  c.prepared = prepared_;
  c.phase_step = phase_step_;
  c.last_check_phi = last_check_phi_;
  c.prepared_at_rest = prepared_at_rest_;
  return c;
}

void TappingRun::restore(const Checkpoint& c) {
  world_.restore(c.world);
  taps_done_ = c.taps_done;
  prepared_ = c.prepared;
  prepared_at_rest_ = c.prepared ? c.prepared_at_rest : std::nullopt;
  phase_step_ = c.phase_step;
  last_check_phi_ = c.last_check_phi;
}

void TappingRun::emit_checkpoint(const TappingOptions& options) const {
  const std::string blob = encode_checkpoint(checkpoint());
  for (TapSink* s : options.sinks) s->on_checkpoint(taps_done_, blob);
}

// One step of pouring and settling; true when the preparation is over.
bool TappingRun::preparation_step(const TappingOptions& options) {
  world_.step(scene_.gravity);
  ++phase_step_;
  if (phase_step_ % window_steps_ != 0 && phase_step_ < preparation_steps_) return false;
  const double phi = phi_now();
  const bool rest = at_rest(phi, last_check_phi_);
  last_check_phi_ = phi;
  if (!rest && phase_step_ < preparation_steps_) return false;
  prepared_ = true;
  prepared_at_rest_ = rest;
  phase_step_ = 0;
  last_check_phi_ = kNoPhi;
  emit_checkpoint(options);
  return true;
}

void TappingRun::tap_step(const TappingOptions& options) {
  const double tap_time = static_cast<double>(phase_step_ + 1) * scene_.time_step;
  world_.step(protocol_gravity(scene_.protocol, scene_.gravity, tap_time));
  ++phase_step_;
  const bool adaptive = scene_.protocol.settle == SettleMode::kAdaptive;
  if (!adaptive && phase_step_ == period_steps_ - window_steps_) last_check_phi_ = phi_now();
  if (phase_step_ <= excitation_steps_) return;
  ++relaxation_steps_;
  const std::int64_t relaxed = phase_step_ - excitation_steps_;
  const bool at_end = phase_step_ >= end_steps_;
  bool measure_now = at_end;
  if (adaptive && !at_end && relaxed % window_steps_ == 0) {
    const double phi = phi_now();
    measure_now = at_rest(phi, last_check_phi_);
    if (!measure_now) last_check_phi_ = phi;
  }
  if (!measure_now) return;
  const TapRecord record = measure();
  for (TapSink* s : options.sinks) s->on_tap(record);
  ++taps_done_;
  phase_step_ = 0;
  last_check_phi_ = kNoPhi;
  if (options.on_tap) options.on_tap(record);
  const bool last = taps_done_ >= scene_.protocol.taps;
  if (last || (scene_.checkpoint_every > 0 && taps_done_ % scene_.checkpoint_every == 0)) {
    emit_checkpoint(options);
  }
}

RunOutcome TappingRun::run(const TappingOptions& options) {
  std::int64_t since_progress = 0;
  while (taps_done_ < scene_.protocol.taps) {
    if (options.stop != nullptr && options.stop->load(std::memory_order_relaxed)) {
      emit_checkpoint(options);
      return RunOutcome::kStopped;
    }
    if (!prepared_) {
      preparation_step(options);
      if (!prepared_ && options.cancel != nullptr &&
          options.cancel->load(std::memory_order_relaxed)) {
        emit_checkpoint(options);
        return RunOutcome::kCancelled;
      }
    } else {
      tap_step(options);
      if (phase_step_ == 0 && taps_done_ < scene_.protocol.taps && options.cancel != nullptr &&
          options.cancel->load(std::memory_order_relaxed)) {
        emit_checkpoint(options);
        return RunOutcome::kCancelled;
      }
    }
    if (options.on_progress && ++since_progress >= options.progress_every) {
      since_progress = 0;
      options.on_progress();
    }
  }
  return RunOutcome::kFinished;
}

}  // namespace edwards
