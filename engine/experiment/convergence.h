#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/experiment/scene.h"

namespace edwards {

// A convergence study: one scene (protocol "none") run at several time steps with each
// integrator, every run compared at the same final time with a reference run at a much
// smaller time step (docs/convergence.md).
struct ConvergenceOptions {
  std::vector<double> time_steps{1e-4, 5e-5, 2.5e-5, 1e-5, 5e-6};
  std::vector<IntegratorKind> integrators{IntegratorKind::kGear6, IntegratorKind::kVerlet};
  double reference_time_step = 0.0;  // 0: the smallest of time_steps / 10
  IntegratorKind reference_integrator = IntegratorKind::kGear6;
  double duration = 0.0;  // 0: the scene's protocol.duration
  // Runs combinations the integrator cannot damp stably (the steps-per-contact check stays).
  bool allow_unstable = false;
  // Also runs the reference integrator at twice the reference time step: its error bounds the
  // reference's own.
  bool check_reference = true;
  // Told before each run starts ("gear6 dt=1e-05").
  std::function<void(const std::string&)> on_run_start;
};

enum class RunRole { kReference, kReferenceCheck, kStudy };
std::string_view run_role_name(RunRole role);  // "reference", "check", "run"

// One row of the study. Numbers that do not exist for the row are NaN.
struct ConvergenceRow {
  RunRole role = RunRole::kStudy;
  IntegratorKind integrator = IntegratorKind::kGear6;
  double time_step = 0.0;
  std::string status;  // "ok", "refused: <why>", "unstable: <message>"
  std::uint64_t steps = 0;
  double steps_per_contact = 0.0;  // shortest contact time / time step
  double damping_number = 0.0;     // largest damping rate x time step (stability needs < limit)
  double wall_seconds = 0.0;       // NaN when not run
  // At the final time, against the reference. Positions in units of the smallest circumradius.
  double position_rms = 0.0;
  double position_max = 0.0;
  double angle_rms = 0.0;                 // rad
  double angle_max = 0.0;                 // rad
  double kinetic_energy_per_grain = 0.0;  // J
  double kinetic_energy_error = 0.0;      // |KE - KE_ref| / KE_ref
  // Single-body scenes: rebound / impact normal speed of the first wall contact.
  double restitution = 0.0;
  double restitution_error = 0.0;  // |e - e_ref|
  bool ok() const { return status == "ok"; }
};

struct ConvergenceStudy {
  double duration = 0.0;
  double length_unit = 0.0;  // smallest circumradius, m
  int bodies = 0;
  std::vector<ConvergenceRow> rows;  // reference, check (if asked), then integrator-major
};

// Runs the study. Throws SceneError for an unusable scene or options (protocol not "none", a
// duration that is not positive, a reference that is refused), SimulationError if the reference
// run itself fails; any other run's failure is a row.
ConvergenceStudy run_convergence(const Scene& scene, const ConvergenceOptions& options);

}  // namespace edwards
