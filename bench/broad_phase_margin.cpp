// The broad phase's fat-box margin against the cost of a tap: a larger margin means fewer
// rebuilds (serial, a few plain steps each) but more candidate pairs to reject every step. The
// margin changes no result (a pair's spring is reset whenever it is apart, and every touching
// pair is a candidate at any margin), so each tap's phi is printed bit for bit to show it.
//   build/bin/broad_phase_margin SCENE.json TAPS THREADS MARGIN [MARGIN...]
// MARGIN is a fraction of the smallest circumradius. Per tap after the first (which includes
// the preparation): CPU and wall seconds, steps, rebuilds.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "engine/experiment/run.h"

namespace {

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

class PrintPhi : public edwards::TapSink {
 public:
  void on_tap(const edwards::TapRecord& t) override {
    std::printf("  tap %d phi %.17g", t.tap, t.phi);
  }
  void on_checkpoint(std::int32_t, const std::string&) override {}
};

}  // namespace

int main(int argc, char** argv) {
  using namespace edwards;
  if (argc < 5) {
    std::fprintf(stderr, "usage: broad_phase_margin SCENE.json TAPS THREADS MARGIN [MARGIN...]\n");
    return 2;
  }
  for (int a = 4; a < argc; ++a) {
    Scene scene = load_scene_file(argv[1]);
    scene.protocol.taps = std::atoi(argv[2]);
    scene.threads = std::atoi(argv[3]);
    BuildOptions options;
    options.broad_phase_margin_fraction = std::atof(argv[a]);
    Run run(scene, options);
    std::printf("margin %s (x smallest circumradius), %d threads\n", argv[a], scene.threads);
    PrintPhi sink;
    TappingOptions o;
    o.sinks = {&sink};
    double cpu = cpu_seconds();
    auto wall = std::chrono::steady_clock::now();
    std::uint64_t steps = 0;
    std::uint64_t rebuilds = 0;
    double total_cpu = 0.0;
    double total_wall = 0.0;
    std::uint64_t total_steps = 0;
    std::uint64_t total_rebuilds = 0;
    o.on_tap = [&](const TapRecord& t) {
      const World& w = run.world();
      const double c = cpu_seconds() - cpu;
      const auto now = std::chrono::steady_clock::now();
      const double s = std::chrono::duration<double>(now - wall).count();
      const std::uint64_t dn = w.step_count() - steps;
      const std::uint64_t dr = w.broad_phase_rebuilds() - rebuilds;
      std::printf("  cpu %.2f s wall %.2f s steps %llu rebuilds %llu\n", c, s,
                  static_cast<unsigned long long>(dn), static_cast<unsigned long long>(dr));
      if (t.tap > 1) {
        total_cpu += c;
        total_wall += s;
        total_steps += dn;
        total_rebuilds += dr;
      }
      cpu += c;
      wall = now;
      steps = w.step_count();
      rebuilds = w.broad_phase_rebuilds();
    };
    run.tapping().run(o);
    std::printf(
        "  taps 2..%d: cpu %.2f s, wall %.2f s, %llu steps, %llu rebuilds (1 per %.0f steps)\n",
        scene.protocol.taps, total_cpu, total_wall, static_cast<unsigned long long>(total_steps),
        static_cast<unsigned long long>(total_rebuilds),
        total_rebuilds > 0 ? static_cast<double>(total_steps) / static_cast<double>(total_rebuilds)
                           : 0.0);
  }
  return 0;
}
