#include "engine/experiment/convergence.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "engine/dynamics/world.h"
#include "engine/experiment/build_world.h"

namespace edwards {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The final state of one run and what was measured on the way.
struct Outcome {
  std::vector<Vec2> position;
  std::vector<double> angle;
  double kinetic_energy = 0.0;
  double restitution = kNaN;
  double wall_seconds = 0.0;
  std::uint64_t steps = 0;
};

// Restitution of the first wall contact of a single body: the normal speed after the contact
// ends over the one before it began. Undefined (NaN) if the body touches two walls at once, or
// the contact has not ended by the final time.
class BounceMonitor {
 public:
  explicit BounceMonitor(const World& world) : before_(world.velocity(0)) {}

  void after_step(const World& world) {
    if (phase_ == Phase::kDone || phase_ == Phase::kInvalid) return;
    const auto n = static_cast<std::uint32_t>(world.body_count());
    int touching = 0;
    Vec2 normal;
    for (std::size_t k = 0; k < world.contacts().size(); ++k) {
      const ContactRecord& c = world.contacts()[k];
      const ContactOutput& o = world.contact_outputs()[k];
      if (c.touching && c.pair.j >= n) {
        ++touching;
        normal = o.normal;
      }
    }
    if (touching > 1) {
      phase_ = Phase::kInvalid;
    } else if (phase_ == Phase::kApproach) {
      if (touching == 0) {
        before_ = world.velocity(0);
      } else {
        normal_ = normal;  // from the body towards the wall
        impact_ = dot(before_, normal_);
        phase_ = Phase::kContact;
      }
    } else if (touching == 0) {
      restitution_ = -dot(world.velocity(0), normal_) / impact_;
      phase_ = Phase::kDone;
    }
  }

  double restitution() const { return phase_ == Phase::kDone ? restitution_ : kNaN; }

 private:
  enum class Phase { kApproach, kContact, kDone, kInvalid };
  Phase phase_ = Phase::kApproach;
  Vec2 before_;
  Vec2 normal_;
  double impact_ = 0.0;
  double restitution_ = kNaN;
};

std::uint64_t steps_for(double duration, double dt) {
  const double exact = duration / dt;
  const auto steps = static_cast<std::uint64_t>(std::llround(exact));
  // Runs are compared at the same final time, so every one must land on it exactly.
  if (steps == 0 || std::abs(static_cast<double>(steps) * dt - duration) > 1e-9 * duration) {
    return 0;
  }
  return steps;
}

Outcome integrate(World& world, const Scene& scene, std::uint64_t steps) {
  const bool single = world.body_count() == 1;
  BounceMonitor bounce(world);
  const auto start = std::chrono::steady_clock::now();
  for (std::uint64_t s = 0; s < steps; ++s) {
    world.step(scene.gravity);
    if (single) bounce.after_step(world);
  }
  Outcome out;
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.steps = steps;
  for (int i = 0; i < world.body_count(); ++i) {
    out.position.push_back(world.position(i));
    out.angle.push_back(world.angle(i));
  }
  out.kinetic_energy = world.kinetic_energy();
  out.restitution = bounce.restitution();
  return out;
}

std::string scene_error_message(const SceneError& e) {
  const std::string what = e.what();
  const std::string prefix = e.field() + ": ";
  return what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
}

void fill_errors(ConvergenceRow& row, const Outcome& run, const Outcome& ref, double unit) {
  double sum_p = 0.0;
  double max_p = 0.0;
  double sum_a = 0.0;
  double max_a = 0.0;
  const std::size_t n = ref.position.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double dp = length(run.position[i] - ref.position[i]);
    const double da = std::abs(run.angle[i] - ref.angle[i]);
    sum_p += dp * dp;
    sum_a += da * da;
    max_p = std::max(max_p, dp);
    max_a = std::max(max_a, da);
  }
  const double count = static_cast<double>(std::max<std::size_t>(n, 1));
  row.position_rms = std::sqrt(sum_p / count) / unit;
  row.position_max = max_p / unit;
  row.angle_rms = std::sqrt(sum_a / count);
  row.angle_max = max_a;
  row.kinetic_energy_per_grain = run.kinetic_energy / count;
  row.kinetic_energy_error =
      ref.kinetic_energy > 0.0
          ? std::abs(run.kinetic_energy - ref.kinetic_energy) / ref.kinetic_energy
          : kNaN;
  row.restitution = run.restitution;
  row.restitution_error = std::abs(run.restitution - ref.restitution);  // NaN if either is
}

ConvergenceRow missing_row(RunRole role, IntegratorKind integrator, double dt) {
  ConvergenceRow row;
  row.role = role;
  row.integrator = integrator;
  row.time_step = dt;
  row.steps_per_contact = kNaN;
  row.damping_number = kNaN;
  row.wall_seconds = kNaN;
  row.position_rms = row.position_max = kNaN;
  row.angle_rms = row.angle_max = kNaN;
  row.kinetic_energy_per_grain = row.kinetic_energy_error = kNaN;
  row.restitution = row.restitution_error = kNaN;
  return row;
}

double round_to_15_digits(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.15g", x);
  return std::strtod(buffer, nullptr);
}

std::string label(IntegratorKind integrator, double dt) {
  std::ostringstream o;
  o << integrator_name(integrator) << " dt=" << dt;
  return o.str();
}

}  // namespace

std::string_view run_role_name(RunRole role) {
  switch (role) {
    case RunRole::kReference:
      return "reference";
    case RunRole::kReferenceCheck:
      return "check";
    case RunRole::kStudy:
      break;
  }
  return "run";
}

ConvergenceStudy run_convergence(const Scene& scene, const ConvergenceOptions& options) {
  if (scene.protocol.kind != ProtocolKind::kNone) {
    throw SceneError("protocol.kind", "a convergence study needs protocol \"none\", not \"" +
                                          std::string(protocol_kind_name(scene.protocol.kind)) +
                                          "\"");
  }
  if (options.time_steps.empty() || options.integrators.empty()) {
    throw SceneError("--time-steps", "give at least one time step and one integrator");
  }
  for (double dt : options.time_steps) {
    if (!(dt > 0.0) || !std::isfinite(dt)) {
      throw SceneError("--time-steps", "time steps must be positive and finite");
    }
  }
  ConvergenceStudy study;
  study.duration = options.duration > 0.0 ? options.duration : scene.protocol.duration;
  if (!(study.duration > 0.0)) {
    throw SceneError("protocol.duration", "the run needs a positive duration");
  }
  const double smallest = *std::min_element(options.time_steps.begin(), options.time_steps.end());
  // Rounded to 15 digits so that smallest / 10 prints as 5e-07, not 5.000000000000001e-07.
  const double ref_dt = options.reference_time_step > 0.0 ? options.reference_time_step
                                                          : round_to_15_digits(smallest / 10.0);

  auto scene_at = [&scene](IntegratorKind integrator, double dt) {
    Scene s = scene;
    s.integrator = integrator;
    s.time_step = dt;
    return s;
  };

  // The reference: refused or failing, there is nothing to compare with.
  const Scene ref_scene = scene_at(options.reference_integrator, ref_dt);
  const std::uint64_t ref_steps = steps_for(study.duration, ref_dt);
  if (ref_steps == 0) {
    throw SceneError("--reference-time-step",
                     "the duration is not a whole number of reference time steps");
  }
  if (options.on_run_start) {
    options.on_run_start("reference " + label(options.reference_integrator, ref_dt));
  }
  World ref_world = [&ref_scene] {
    try {
      return build_world(ref_scene);
    } catch (const SceneError& e) {
      if (e.field() != "time_step") throw;
      throw SceneError("--reference-time-step", scene_error_message(e));
    }
  }();
  study.bodies = ref_world.body_count();
  study.length_unit = std::numeric_limits<double>::infinity();
  for (int i = 0; i < ref_world.body_count(); ++i) {
    study.length_unit = std::min(study.length_unit, ref_world.shape(i).circumradius);
  }
  if (study.bodies == 0) throw SceneError("bodies", "the scene has no grains to compare");
  const double t_c = ref_world.shortest_contact_time().seconds;
  const double rate = ref_world.largest_damping_rate(kStabilityContacts).per_second;
  const Outcome reference = integrate(ref_world, ref_scene, ref_steps);

  struct Done {
    IntegratorKind integrator;
    double dt;
    Outcome outcome;
  };
  std::vector<Done> done{{options.reference_integrator, ref_dt, reference}};

  auto run_row = [&](RunRole role, IntegratorKind integrator, double dt) {
    ConvergenceRow row = missing_row(role, integrator, dt);
    row.steps_per_contact = t_c / dt;
    row.damping_number = rate * dt;
    for (const Done& d : done) {
      if (d.integrator == integrator && d.dt == dt) {  // the same run: do not repeat it
        row.status = "ok";
        row.steps = d.outcome.steps;
        row.wall_seconds = d.outcome.wall_seconds;
        fill_errors(row, d.outcome, reference, study.length_unit);
        return row;
      }
    }
    const std::uint64_t steps = steps_for(study.duration, dt);
    if (steps == 0) {
      std::ostringstream m;
      m << "refused: the duration " << study.duration << " s is not a whole number of steps";
      row.status = m.str();
      return row;
    }
    const Scene s = scene_at(integrator, dt);
    BuildOptions checks;
    checks.check_stability = !options.allow_unstable;
    try {
      World world = build_world(s, BuildOptions{false, false, std::nullopt});
      check_time_step(s, world, checks);
      if (options.on_run_start) options.on_run_start(label(integrator, dt));
      const auto start = std::chrono::steady_clock::now();
      try {
        const Outcome out = integrate(world, s, steps);
        row.status = "ok";
        row.steps = out.steps;
        row.wall_seconds = out.wall_seconds;
        fill_errors(row, out, reference, study.length_unit);
        done.push_back({integrator, dt, out});
      } catch (const SimulationError& e) {
        row.status = std::string("unstable: ") + e.what();
        row.steps = world.step_count();
        row.wall_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      }
    } catch (const SceneError& e) {
      row.status = "refused: " + scene_error_message(e);
    }
    return row;
  };

  ConvergenceRow ref_row = run_row(RunRole::kReference, options.reference_integrator, ref_dt);
  study.rows.push_back(ref_row);
  if (options.check_reference) {
    study.rows.push_back(
        run_row(RunRole::kReferenceCheck, options.reference_integrator, 2.0 * ref_dt));
  }
  for (IntegratorKind integrator : options.integrators) {
    for (double dt : options.time_steps)
      study.rows.push_back(run_row(RunRole::kStudy, integrator, dt));
  }
  return study;
}

}  // namespace edwards
