// Cost per step and memory against the grain count N: settled bidisperse decagon piles with the
// paper pile's make-up (544 : 640 of r = 9 / 6.36 mm) and height (box width 0.48 m x N / 1184,
// so the pile stays ~0.5 m tall), timed at rest.
//   build/bin/scaling [--sizes 300,1184,10000,100000] [--budget 2e7] [--min-steps 20]
// Each size times max(min-steps, budget / N) steps in a child process of its own, so that its
// peak RSS (getrusage ru_maxrss) is its own; "bytes/grain" is the RSS the pile added over N.
// Piles settle with Verlet at 5e-5 s for 3 s, above 20 000 grains for 1 s (3 s of 10^5 grains
// take about 40 min here; the paper pile has 2170 contacts after 1 s, 2168 after 3 s), and are
// cached in the build directory (bench/settled_pile.h). A size's first run settles in a child
// of its own, so the timed child always starts from the cache.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include "bench/settled_pile.h"

namespace {

using edwards::Scene;
using edwards::World;

constexpr int kPaperGrains = 1184;

Scene pile_scene(int n) {
  Scene s = edwards::bench::paper_pile_scene();
  if (n == kPaperGrains) return s;  // exactly the paper pile: shares pile_steps' cache
  const int large = static_cast<int>(std::lround(544.0 * n / kPaperGrains));
  s.grains[0].count = large;
  s.grains[1].count = n - large;
  s.box->width = 0.48 * n / kPaperGrains;
  return s;
}

long settle_steps(int n) { return n > 20000 ? 20000 : 60000; }

std::string cache_name(int n) {
  if (n == kPaperGrains) return "bench_pile_settled_60000.ckpt";
  return "bench_scaling_" + std::to_string(n) + "_" + std::to_string(settle_steps(n)) + ".ckpt";
}

double rss_now_mib() {
  long pages = 0, resident = 0;
  std::ifstream("/proc/self/statm") >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1048576.0;
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // KiB on Linux
}

// Runs `f` in a child process; false if it failed.
template <class F>
bool in_child(F f) {
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    int rc = 0;
    try {
      f();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "scaling: %s\n", e.what());
      rc = 1;
    }
    std::fflush(stdout);
    _exit(rc);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// CPU seconds of this process: on the loaded machine they vary less than wall time.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Writes the CPU ns per particle-step and the RSS growth (bytes) to `report` for the parent.
void time_pile(int n, long steps, int report) {
  const double base_mib = rss_now_mib();
  const Scene scene = pile_scene(n);
  auto world = edwards::bench::settled_world(scene, settle_steps(n), cache_name(n));
  world->step(scene.gravity);  // lays the restored state out and rebuilds the broad phase
  // Steps with a broad-phase rebuild (all bodies re-sorted, all pairs re-listed) apart: one
  // moving grain triggers it, so they get more frequent as N grows.
  double cpu = 0.0, rebuild_cpu = 0.0;
  long rebuild_steps = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) {
    const auto before = world->broad_phase_rebuilds();
    const double c = cpu_seconds();
    world->step(scene.gravity);
    const double dc = cpu_seconds() - c;
    cpu += dc;
    if (world->broad_phase_rebuilds() != before) {
      rebuild_cpu += dc;
      ++rebuild_steps;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const long plain_steps = steps - rebuild_steps;
  const double ns = 1e9 * cpu / (static_cast<double>(steps) * n);
  const int contacts = world->touching_contact_count();
  const double now = rss_now_mib();
  // ru_maxrss can trail the current RSS (the kernel syncs its counters in batches).
  const double peak = std::max(peak_rss_mib(), now);
  const double result[2] = {ns, (now - base_mib) * 1048576.0};
  if (write(report, result, sizeof result) != static_cast<ssize_t>(sizeof result)) {
    std::perror("scaling");
  }
  std::printf(
      "| %d | %.3f | %ld | %ld | %.1f | %.1f | %.0f | %ld | %.1f | %.0f | %d | %.2f | %zu | %.1f "
      "| %.1f | %.0f |\n",
      n, scene.box->width, settle_steps(n), steps, 1e6 * wall / static_cast<double>(steps),
      1e6 * cpu / static_cast<double>(steps), ns, rebuild_steps,
      plain_steps > 0 ? 1e6 * (cpu - rebuild_cpu) / static_cast<double>(plain_steps) : 0.0,
      rebuild_steps > 0 ? 1e6 * rebuild_cpu / static_cast<double>(rebuild_steps) : 0.0, contacts,
      2.0 * contacts / n, world->contacts().size(), peak, now, (now - base_mib) * 1048576.0 / n);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes = {300, kPaperGrains, 10000, 100000};
  double budget = 2e7;  // particle-steps timed per size
  long min_steps = 20;
  for (int k = 1; k + 1 < argc; k += 2) {
    if (std::strcmp(argv[k], "--sizes") == 0) {
      sizes.clear();
      for (char* p = std::strtok(argv[k + 1], ","); p != nullptr; p = std::strtok(nullptr, ",")) {
        sizes.push_back(std::atoi(p));
      }
    } else if (std::strcmp(argv[k], "--budget") == 0) {
      budget = std::atof(argv[k + 1]);
    } else if (std::strcmp(argv[k], "--min-steps") == 0) {
      min_steps = std::atol(argv[k + 1]);
    } else {
      std::fprintf(stderr,
                   "usage: scaling [--sizes N,N,...] [--budget PARTICLE_STEPS] "
                   "[--min-steps M]\n");
      return 2;
    }
  }
  std::printf(
      "| N | box m | settle steps | timed steps | wall us/step | CPU us/step | "
      "CPU ns/particle-step | steps with rebuild | CPU us, other steps | CPU us, rebuild steps | "
      "contacts | "
      "2 contacts / N | candidate pairs | peak RSS MiB | RSS after MiB | bytes/grain |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  int report[2];
  if (pipe(report) != 0) return 1;
  struct Cost {
    int n;
    double ns, bytes;
  };
  std::vector<Cost> cost;
  int failed = 0;
  for (int n : sizes) {
    if (n < 2) continue;
    const long steps = std::max(min_steps, static_cast<long>(budget / n));
    // Settle (or find the cache) first, so the timed child's peak is not the settling's.
    if (!in_child([&] {
          edwards::bench::settled_world(pile_scene(n), settle_steps(n), cache_name(n));
        }) ||
        !in_child([&] { time_pile(n, steps, report[1]); })) {
      std::fprintf(stderr, "scaling: N = %d failed\n", n);
      ++failed;
      continue;
    }
    double result[2];
    if (read(report[0], result, sizeof result) == static_cast<ssize_t>(sizeof result)) {
      cost.push_back({n, result[0], result[1]});
    }
  }
  // Linear cost: the same ns per particle-step at every N, the same bytes per added grain.
  for (const Cost& c0 : cost) {
    if (c0.n != kPaperGrains) continue;
    std::printf("\nCPU ns/particle-step relative to N = %d:", c0.n);
    for (const Cost& c : cost) std::printf("  %d: %.2f", c.n, c.ns / c0.ns);
    std::printf("\n");
  }
  std::printf("RSS added per grain between sizes:");
  for (std::size_t k = 1; k < cost.size(); ++k) {
    std::printf("  %d-%d: %.0f B", cost[k - 1].n, cost[k].n,
                (cost[k].bytes - cost[k - 1].bytes) / (cost[k].n - cost[k - 1].n));
  }
  std::printf("\n");
  return failed == 0 ? 0 : 1;
}
