// Particle-steps per second of the paper's 1184-decagon pile (shared/peers/README.md compares
// LAMMPS and Box2D on the same pile): poured, settled, then timed at rest.
//   build/bin/bench_pile --benchmark_counters_tabular=true
// EDWARDS_BENCH_SETTLE_STEPS (default 60000 = 3 s at 5e-5 s) sets the settling before timing.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "engine/experiment/build_world.h"
#include "engine/experiment/scene.h"

namespace {

using edwards::World;

edwards::Scene paper_pile(edwards::IntegratorKind integrator, double dt) {
  edwards::Scene s =
      edwards::load_scene_file(std::string(EDWARDS_SOURCE_DIR) + "/scenes/paper-pile-settle.json");
  s.integrator = integrator;
  s.time_step = dt;
  return s;
}

long settle_steps() {
  const char* v = std::getenv("EDWARDS_BENCH_SETTLE_STEPS");
  return v != nullptr ? std::atol(v) : 60000;
}

// The settled pile, built once per process (settling takes most of a minute).
World& settled_pile() {
  static std::unique_ptr<World> world = [] {
    const edwards::Scene s = paper_pile(edwards::IntegratorKind::kVerlet, 5e-5);
    auto w = std::make_unique<World>(edwards::build_world(s));
    for (long k = 0; k < settle_steps(); ++k) w->step(s.gravity);
    return w;
  }();
  return *world;
}

void BM_SettledPileStep(benchmark::State& state) {
  World& w = settled_pile();
  const edwards::Vec2 g{0.0, -9.81};
  for (auto _ : state) w.step(g);
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * w.body_count(), benchmark::Counter::kIsRate);
  state.counters["contacts"] = w.touching_contact_count();
  state.counters["candidates"] = static_cast<double>(w.contacts().size());
  state.counters["kinetic_energy"] = w.kinetic_energy();
}
BENCHMARK(BM_SettledPileStep)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

void BM_PouringPileStep(benchmark::State& state) {
  const edwards::Scene s = paper_pile(edwards::IntegratorKind::kVerlet, 5e-5);
  World w = edwards::build_world(s);
  for (auto _ : state) w.step(s.gravity);
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * w.body_count(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PouringPileStep)->Unit(benchmark::kMicrosecond)->Iterations(4000);

}  // namespace

BENCHMARK_MAIN();
