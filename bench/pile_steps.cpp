// Steps the settled 1184-decagon paper pile N times and prints the time per step; for
// instruction counts under callgrind (no hardware counters on these machines):
//   valgrind --tool=callgrind --callgrind-out-file=cg.out build/bin/pile_steps 200
// The difference of the totals for N = 200 and N = 0 over 200 is the cost of one step.
// A second argument sets the threads per step: build/bin/pile_steps 3000 2
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "bench/settled_pile.h"

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 1000;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 1;
  auto world = edwards::bench::settled_paper_pile(threads);
  const auto start = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) world->step({0.0, -9.81});
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (steps > 0) {
    std::printf(
        "%ld steps of %d grains, %d contacts, %d threads: %.1f us/step, %.3g particle-steps/s\n",
        steps, world->body_count(), world->touching_contact_count(), threads,
        1e6 * wall / static_cast<double>(steps),
        static_cast<double>(steps) * world->body_count() / wall);
  }
  return 0;
}
