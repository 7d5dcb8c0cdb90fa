#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "engine/dynamics/world.h"
#include "engine/experiment/checkpoint.h"
#include "engine/experiment/scene.h"
#include "engine/experiment/tap_record.h"

namespace edwards {

struct TappingOptions {
  std::vector<TapSink*> sinks;              // every tap and checkpoint goes to each
  const std::atomic<bool>* stop = nullptr;  // set from a signal: checkpoint and return
  // Set to end the run at the next tap boundary, or at once while pouring and settling (a
  // cancelled job keeps its taps). Checkpoints fall every scene.checkpoint_every taps.
  const std::atomic<bool>* cancel = nullptr;
  std::function<void(const TapRecord&)> on_tap;
  // Called about every `progress_every` steps (progress lines during long taps).
  std::function<void()> on_progress;
  int progress_every = 2000;
};

enum class RunOutcome { kFinished, kStopped, kCancelled };

// The paper's experiment (sections "Excitation protocols" and "Determination of
// compactivity"): the grains are poured and settled (not a tap), then every tap is an
// excitation (pulse or turn) followed by a relaxation under rest gravity, and the measurement
// at its end. The relaxation lasts the fixed period, or with settle "adaptive" ends at the
// first rest check that holds (never later than the period). Rest checks fall every
// rest_window after the excitation; a fixed relaxation checks once, rest_window before its end.
class TappingRun {
 public:
  // `world` must be freshly built from `scene` (build_world), or be restored next.
  TappingRun(const Scene& scene, World& world);

  void restore(const Checkpoint& checkpoint);
  Checkpoint checkpoint() const;

  // Runs until every tap is done, or until `stop` is set (then a checkpoint goes to the sinks).
  RunOutcome run(const TappingOptions& options);

  std::int32_t taps_done() const { return taps_done_; }
  bool prepared() const { return prepared_; }
  // Once prepared: whether the preparation ended at rest (false: it hit
  // protocol.preparation_time); empty before, or when restored from a checkpoint that did not
  // record it.
  std::optional<bool> prepared_at_rest() const { return prepared_at_rest_; }
  // Steps spent relaxing, summed over the taps of this process (to compare settle modes).
  std::uint64_t relaxation_steps() const { return relaxation_steps_; }

  // The rest criterion against the phi of the previous check (docs/physics.md, "Rest").
  bool at_rest(double phi_now, double phi_before) const;

 private:
  bool preparation_step(const TappingOptions& options);
  void tap_step(const TappingOptions& options);
  TapRecord measure() const;
  void emit_checkpoint(const TappingOptions& options) const;
  double phi_now() const;

  const Scene& scene_;
  World& world_;
  TestVolume square_;
  double total_mass_ = 0.0;
  std::int64_t excitation_steps_ = 0;
  std::int64_t period_steps_ = 0;
  std::int64_t end_steps_ = 0;  // a tap ends here at the latest: the period, or max_relaxation
  std::int64_t window_steps_ = 0;
  std::int64_t preparation_steps_ = 0;

  std::int32_t taps_done_ = 0;
  bool prepared_ = false;
  std::optional<bool> prepared_at_rest_;
  std::int64_t phase_step_ = 0;
  double last_check_phi_;
  std::uint64_t relaxation_steps_ = 0;
};

}  // namespace edwards
