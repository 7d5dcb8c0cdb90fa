// Steps the settled 1184-decagon paper pile N times and prints the time per step; for
// instruction counts under callgrind (no hardware counters on these machines):
//   valgrind --tool=callgrind --callgrind-out-file=cg.out build/bin/pile_steps 200
// The difference of the totals for N = 200 and N = 0 over 200 is the cost of one step.
// A second argument sets the threads per step: build/bin/pile_steps 3000 2
// A third, gear6, steps the same settled pile with Gear's method at 1e-5 s (its stable step for
// the paper's material; docs/convergence.md) instead of Verlet at 5e-5 s: the cost per step of
// the integrator the paper used.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/settled_pile.h"

namespace {

// The settled Verlet pile as a Gear state at `time_step`: the scaled derivatives
// r[k] = q^(k) dt^k / k! rescaled to the new step, the higher ones zero (as at any Gear start).
std::unique_ptr<edwards::World> as_gear6(const edwards::World& verlet, double time_step,
                                         int threads) {
  edwards::Scene scene = edwards::bench::paper_pile_scene();
  scene.integrator = edwards::IntegratorKind::kGear6;
  scene.time_step = time_step;
  scene.threads = threads;
  auto gear = std::make_unique<edwards::World>(edwards::build_world(scene));
  edwards::World::Snapshot snapshot = verlet.snapshot();
  const double ratio = time_step / snapshot.state.time_step;
  snapshot.state.kind = edwards::IntegratorKind::kGear6;
  snapshot.state.time_step = time_step;
  for (double& x : snapshot.state.r[1]) x *= ratio;
  for (double& x : snapshot.state.r[2]) x *= ratio * ratio;
  for (int k = 3; k < 6; ++k) snapshot.state.r[k].assign(snapshot.state.r[0].size(), 0.0);
  gear->restore(snapshot);
  return gear;
}

}  // namespace

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 1000;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 1;
  const std::string integrator = argc > 3 ? argv[3] : "verlet";
  if (integrator != "verlet" && integrator != "gear6") {
    std::fprintf(stderr, "pile_steps: integrator: expected verlet or gear6, got %s\n",
                 integrator.c_str());
    return 2;
  }
  auto world = edwards::bench::settled_paper_pile(threads);
  if (integrator == "gear6") world = as_gear6(*world, 1e-5, threads);
  const auto start = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) world->step({0.0, -9.81});
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (steps > 0) {
    std::printf(
        "%ld %s steps of %d grains, %d contacts, %d threads: %.1f us/step, %.3g particle-steps/s\n",
        steps, integrator.c_str(), world->body_count(), world->touching_contact_count(), threads,
        1e6 * wall / static_cast<double>(steps),
        static_cast<double>(steps) * world->body_count() / wall);
  }
  return 0;
}
