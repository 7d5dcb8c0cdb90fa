// Particle-steps per second of the paper's 1184-decagon pile (bench/peers/ compares LAMMPS
// on the same pour): poured, settled, then timed at rest.
//   build/bin/bench_pile --benchmark_counters_tabular=true
// The settled pile is cached in the build directory (bench/settled_pile.h).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "bench/settled_pile.h"
#include "engine/experiment/build_world.h"
#include "engine/experiment/scene.h"

namespace {

using edwards::World;

World& settled_pile() {
  static std::unique_ptr<World> world = edwards::bench::settled_paper_pile();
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
  const edwards::Scene s = edwards::bench::paper_pile_scene();
  World w = edwards::build_world(s);
  for (auto _ : state) w.step(s.gravity);
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * w.body_count(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PouringPileStep)->Unit(benchmark::kMicrosecond)->Iterations(4000);

}  // namespace

BENCHMARK_MAIN();
