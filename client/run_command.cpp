// `edwards run SCENE`: runs a scene locally.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>

#include "client/commands.h"
#include "engine/experiment/build_world.h"
#include "engine/experiment/measurement.h"
#include "engine/experiment/run_plain.h"
#include "engine/experiment/scene.h"
#include "engine/experiment/trace.h"

namespace edwards::cli {

namespace {

std::atomic<bool> g_stop{false};

void on_signal(int /*signal*/) { g_stop.store(true); }

struct RunArgs {
  std::string scene_path;
  std::string trace_path;
  int trace_every = 100;
};

class Progress {
 public:
  Progress(double duration, int bodies)
      : duration_(duration), bodies_(bodies), terminal_(isatty(STDERR_FILENO) == 1),
        start_(std::chrono::steady_clock::now()) {}

  void report(const World& world) {
    const double wall = seconds_since(start_);
    const double fraction = world.time() / duration_;
    if (terminal_) {
      if (wall - last_ < 0.25 && fraction < 1.0) return;
    } else if (fraction < next_fraction_ && fraction < 1.0) {
      return;
    }
    last_ = wall;
    next_fraction_ = fraction + 0.1;
    const double rate = static_cast<double>(world.step_count()) / wall;
    const double left = rate > 0 ? (duration_ - world.time()) / world.time_step() / rate : 0.0;
    std::fprintf(stderr, "%st = %.3f / %.3f s  %.0f steps/s (%.3g particle-steps/s)  KE %.3e J  "
                 "%d contacts  %.0f s left%s",
                 terminal_ ? "\r" : "", world.time(), duration_, rate, rate * bodies_,
                 world.kinetic_energy(), world.touching_contact_count(), left,
                 terminal_ ? "   " : "\n");
    if (terminal_ && fraction >= 1.0) std::fputc('\n', stderr);
  }

  static double seconds_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  }

 private:
  double duration_;
  int bodies_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_;
  double last_ = -1.0;
  double next_fraction_ = 0.0;
};

int run(const RunArgs& args) {
  try {
    const Scene scene = load_scene_file(args.scene_path);
    if (scene.protocol.kind != ProtocolKind::kNone) {
      std::fprintf(stderr,
                   "edwards: protocol.kind: tapping protocols are not implemented yet in this "
                   "version; only \"none\" runs\n");
      return 2;
    }
    World world = build_world(scene);
    std::unique_ptr<TraceWriter> trace;
    if (!args.trace_path.empty()) trace = std::make_unique<TraceWriter>(args.trace_path);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    Progress progress(scene.protocol.duration, world.body_count());
    PlainRunOptions options;
    options.trace = trace.get();
    options.trace_every = args.trace_every;
    options.progress = [&progress](const World& w) { progress.report(w); };
    options.progress_every = 200;
    options.stop = &g_stop;
    const auto start = std::chrono::steady_clock::now();
    const bool finished = run_plain(scene, world, options);
    const double wall = Progress::seconds_since(start);
    if (trace) {
      if (!finished) trace->write(world);
      trace->close();
    }
    std::printf("scene %s: %d grains, %llu steps (t = %.4f s) in %.2f s wall, %.3g particle-steps/s\n",
                scene.name.c_str(), world.body_count(),
                static_cast<unsigned long long>(world.step_count()), world.time(), wall,
                static_cast<double>(world.step_count()) * world.body_count() / wall);
    std::printf("kinetic energy %.4e J, %d contacts, %llu broad-phase rebuilds\n",
                world.kinetic_energy(), world.touching_contact_count(),
                static_cast<unsigned long long>(world.broad_phase_rebuilds()));
    if (scene.box) {
      const TestVolume square = test_volume_of(scene);
      if (square.size > 0.0) {
        const VolumeFraction phi = measure_volume_fraction(world, square);
        std::printf("phi = %.6f (left %.6f, right %.6f) in the square x = %g, y = %g, size %g m\n",
                    phi.phi, phi.phi_left, phi.phi_right, square.x, square.y, square.size);
      }
    }
    if (!finished) {
      std::fprintf(stderr, "edwards: interrupted at t = %.6f s\n", world.time());
      return 130;
    }
    return 0;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "edwards: invalid scene %s: %s\n", args.scene_path.c_str(), e.what());
    return 2;
  } catch (const SimulationError& e) {
    std::fprintf(stderr, "edwards: simulation stopped: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edwards: %s\n", e.what());
    return 1;
  }
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "Run a scene locally");
  cmd->add_option("scene", args->scene_path, "Scene file (JSON)")->required();
  cmd->add_option("--trace", args->trace_path, "Write the trajectory CSV (t,id,x,y,angle,vx,vy,omega)");
  cmd->add_option("--trace-every", args->trace_every, "Trace every K steps")
      ->check(CLI::PositiveNumber);
  cmd->callback([args]() { throw CLI::RuntimeError(run(*args)); });
}

}  // namespace edwards::cli
