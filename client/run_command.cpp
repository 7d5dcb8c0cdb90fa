// `edwards run SCENE` and `edwards run --resume RUN.sqlite`: runs a scene locally;
// `edwards snapshot`: writes a configuration as VTK PolyData and its segregation profile.
#include "client/run_command.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "client/commands.h"
#include "engine/analysis/stats.h"
#include "engine/experiment/build_world.h"
#include "engine/experiment/checkpoint.h"
#include "engine/experiment/measurement.h"
#include "engine/experiment/run.h"
#include "engine/experiment/run_plain.h"
#include "engine/experiment/scene.h"
#include "engine/experiment/tap_csv.h"
#include "engine/experiment/tapping.h"
#include "engine/experiment/trace.h"
#include "engine/experiment/vtk_snapshot.h"
#include "engine/version.h"
#include "server/job_folder.h"
#include "storage/run_file.h"
#include "storage/segregation_json.h"

namespace edwards::cli {

namespace {

std::atomic<bool> g_stop{false};

void on_signal(int /*signal*/) { g_stop.store(true); }

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Progress of a plain integration on stderr: a rewritten line on a terminal, a line every 10 %
// otherwise.
class PlainProgress {
 public:
  PlainProgress(double duration, int bodies)
      : duration_(duration),
        bodies_(bodies),
        terminal_(isatty(STDERR_FILENO) == 1),
        start_(Clock::now()) {}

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
    std::fprintf(stderr,
                 "%st = %.3f / %.3f s  %.0f steps/s (%.3g particle-steps/s)  KE %.3e J  "
                 "%d contacts  %.0f s left%s",
                 terminal_ ? "\r" : "", world.time(), duration_, rate, rate * bodies_,
                 world.kinetic_energy(), world.touching_contact_count(), left,
                 terminal_ ? "   " : "\n");
    if (terminal_ && fraction >= 1.0) std::fputc('\n', stderr);
  }

 private:
  double duration_;
  int bodies_;
  bool terminal_;
  Clock::time_point start_;
  double last_ = -1.0;
  double next_fraction_ = 0.0;
};

// Progress of a tapping run: taps done, phi of the last tap, running mean +- 95 % confidence
// (textbook, uncorrected), steps per second, time left.
class TapProgress {
 public:
  TapProgress(const World& world, int taps_total, int taps_before)
      : world_(world),
        taps_total_(taps_total),
        taps_before_(taps_before),
        terminal_(isatty(STDERR_FILENO) == 1),
        start_(Clock::now()),
        start_steps_(world.step_count()) {}

  void on_tap(const TapRecord& tap) {
    phi_.push_back(tap.phi);
    if (!tap.at_rest) ++not_at_rest_;
    print(true);
  }
  void on_step() {
    if (terminal_) print(false);
  }
  int not_at_rest() const { return not_at_rest_; }

 private:
  void print(bool tap_done) {
    const double wall = seconds_since(start_);
    if (!tap_done && wall - last_ < 0.5) return;
    last_ = wall;
    const double rate = static_cast<double>(world_.step_count() - start_steps_) / wall;
    const int done = taps_before_ + static_cast<int>(phi_.size());
    std::string stats = "preparing";
    if (!phi_.empty()) {
      const double m = analysis::mean(phi_);
      char buffer[160];
      if (phi_.size() >= 2) {
        const double s = analysis::standard_deviation(phi_);
        const analysis::Interval ci = analysis::mean_ci95(m, s, static_cast<double>(phi_.size()));
        std::snprintf(buffer, sizeof(buffer), "phi %.6f  mean %.6f +- %.6f", phi_.back(), m,
                      ci.half_width());
      } else {
        std::snprintf(buffer, sizeof(buffer), "phi %.6f", phi_.back());
      }
      stats = buffer;
    }
    const double per_tap = phi_.empty() ? 0.0 : wall / static_cast<double>(phi_.size());
    const double left = per_tap * (taps_total_ - done);
    std::fprintf(stderr, "%stap %d / %d  %s  %.0f steps/s  %s%s", terminal_ ? "\r" : "", done,
                 taps_total_, stats.c_str(), rate,
                 phi_.empty() ? "" : (std::to_string(static_cast<long>(left)) + " s left").c_str(),
                 terminal_ ? "   " : "\n");
    if (terminal_ && tap_done && done == taps_total_) std::fputc('\n', stderr);
  }

  const World& world_;
  int taps_total_;
  int taps_before_;
  bool terminal_;
  Clock::time_point start_;
  std::uint64_t start_steps_;
  double last_ = -1.0;
  std::vector<double> phi_;
  int not_at_rest_ = 0;
};

void print_summary(const Scene& scene, const World& world, double wall) {
  std::printf(
      "scene %s: %d grains, %llu steps (t = %.4f s) in %.2f s wall, %.3g particle-steps/s\n",
      scene.name.c_str(), world.body_count(), static_cast<unsigned long long>(world.step_count()),
      world.time(), wall, static_cast<double>(world.step_count()) * world.body_count() / wall);
  std::printf("kinetic energy %.4e J, %d contacts, %llu broad-phase rebuilds\n",
              world.kinetic_energy(), world.touching_contact_count(),
              static_cast<unsigned long long>(world.broad_phase_rebuilds()));
  if (!scene.box) return;
  const TestVolume square = test_volume_of(scene);
  if (!(square.size > 0.0)) return;
  const VolumeFraction phi = measure_volume_fraction(world, square);
  std::printf("phi = %.6f (left %.6f, right %.6f) in the square x = %g, y = %g, size %g m\n",
              phi.phi, phi.phi_left, phi.phi_right, square.x, square.y, square.size);
}

int run_plain_scene(const Scene& scene, World& world, const RunArgs& args) {
  if (!args.out_path.empty() || !args.csv_path.empty()) {
    throw SceneError("protocol.kind",
                     "--out and --csv record taps; protocol \"none\" has none (use --trace)");
  }
  std::unique_ptr<TraceWriter> trace;
  if (!args.trace_path.empty()) trace = std::make_unique<TraceWriter>(args.trace_path);
  PlainProgress progress(scene.protocol.duration, world.body_count());
  PlainRunOptions options;
  options.trace = trace.get();
  options.trace_every = args.trace_every;
  options.progress = [&progress](const World& w) { progress.report(w); };
  options.progress_every = 200;
  options.stop = &g_stop;
  const auto start = Clock::now();
  const bool finished = run_plain(scene, world, options);
  const double wall = seconds_since(start);
  if (trace) {
    if (!finished) trace->write(world);
    trace->close();
  }
  print_summary(scene, world, wall);
  if (!args.snapshot_path.empty()) write_vtk_snapshot(world, args.snapshot_path);
  if (!finished) {
    std::fprintf(stderr, "edwards: interrupted at t = %.6f s\n", world.time());
    return 130;
  }
  return 0;
}

int run_tapping_scene(Run& tapping_run, RunFile* run_file, const RunArgs& args) {
  const Scene& scene = tapping_run.scene();
  World& world = tapping_run.world();
  TappingRun& run = tapping_run.tapping();
  std::optional<TapCsvWriter> csv;
  const bool with_stress = scene.measure.stress;
  if (!args.csv_path.empty()) {
    if (!args.resume_path.empty()) {
      csv.emplace(TapCsvWriter::open_for_append(args.csv_path, with_stress, run.taps_done()));
    } else {
      csv.emplace(args.csv_path, with_stress);
    }
  }
  TapProgress progress(world, scene.protocol.taps, run.taps_done());
  TappingOptions options;
  if (run_file != nullptr) options.sinks.push_back(run_file);
  if (csv) options.sinks.push_back(&*csv);
  options.stop = &g_stop;
  options.on_tap = [&progress](const TapRecord& t) { progress.on_tap(t); };
  options.on_progress = [&progress] { progress.on_step(); };
  const auto start = Clock::now();
  RunOutcome outcome;
  try {
    outcome = run.run(options);
  } catch (const SimulationError& e) {
    if (run_file != nullptr) run_file->set_status(RunStatus::kFailed, e.what());
    throw;
  }
  const double wall = seconds_since(start);
  if (csv) csv->close();
  print_summary(scene, world, wall);
  const std::optional<bool> prepared_at_rest = run.prepared_at_rest();
  const char* preparation = !prepared_at_rest   ? "not recorded in the checkpoint resumed from"
                            : *prepared_at_rest ? "ended at rest"
                                                : "hit protocol.preparation_time";
  std::printf("%d taps done; %d measured while not at rest; preparation %s\n", run.taps_done(),
              progress.not_at_rest(), preparation);
  if (!args.snapshot_path.empty()) write_vtk_snapshot(world, args.snapshot_path);
  if (outcome == RunOutcome::kStopped) {
    std::fprintf(stderr, "edwards: interrupted after %d taps%s\n", run.taps_done(),
                 run_file != nullptr ? ("; checkpoint saved, continue with: edwards run --resume " +
                                        run_file->path())
                                           .c_str()
                                     : " (no --out file, nothing to resume from)");
    return 130;
  }
  if (run_file != nullptr) run_file->set_status(RunStatus::kFinished);
  return 0;
}

}  // namespace

int run_locally(const RunArgs& args) {
  const std::string& source = args.resume_path.empty() ? args.scene_path : args.resume_path;
  try {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    if (!args.resume_path.empty()) {
      RunFile run_file = RunFile::open(args.resume_path);
      if (args.taps > 0) {
        try {
          run_file.extend_to(args.taps);
        } catch (const SceneError& e) {
          // The flag is what the user gave; the message keeps the scene's key too.
          std::fprintf(stderr, "edwards: --taps: %s\n", e.what());
          return 2;
        }
        std::fprintf(stderr, "edwards: extending %s to %d taps\n", args.resume_path.c_str(),
                     args.taps);
      }
      Scene scene = parse_scene(run_file.scene());
      if (args.threads > 0) scene.threads = args.threads;
      Run run(std::move(scene));
      const Resumption resumption = run.resume_from(run_file);
      for (const std::string& why : resumption.unusable) {
        std::fprintf(stderr, "edwards: unusable checkpoint (%s), tried an older one\n",
                     why.c_str());
      }
      run_file.set_status(RunStatus::kRunning);
      std::fprintf(stderr, "edwards: resuming %s after tap %d of %d\n", args.resume_path.c_str(),
                   run.tapping().taps_done(), run.scene().protocol.taps);
      return run_tapping_scene(run, &run_file, args);
    }
    Scene scene = args.scene.is_null() ? load_scene_file(args.scene_path) : parse_scene(args.scene);
    if (args.threads > 0) scene.threads = args.threads;
    if (scene.protocol.kind == ProtocolKind::kNone) {
      World world = build_world(scene);
      return run_plain_scene(scene, world, args);
    }
    Run run(std::move(scene));
    std::optional<RunFile> run_file;
    if (!args.out_path.empty()) {
      run_file.emplace(
          RunFile::create(args.out_path, run.scene().source, run.scene().seed, version_string()));
    }
    return run_tapping_scene(run, run_file ? &*run_file : nullptr, args);
  } catch (const SceneError& e) {
    std::fprintf(stderr, "edwards: invalid scene %s: %s\n", source.c_str(), e.what());
    return 2;
  } catch (const SimulationError& e) {
    std::fprintf(stderr, "edwards: simulation stopped: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edwards: %s\n", e.what());
    return 1;
  }
}

namespace {

struct SnapshotArgs {
  std::string input;
  std::string out_path;
  std::string segregation_path;
  bool prepared = false;  // a scene: poured and settled as before its first tap
};

// Stops a tapping run at its first checkpoint: the one taken when pouring and settling ends.
class StopAtFirstCheckpoint : public TapSink {
 public:
  explicit StopAtFirstCheckpoint(std::atomic<bool>& stop) : stop_(stop) {}
  void on_tap(const TapRecord&) override {}
  void on_checkpoint(std::int32_t, const std::string&) override { stop_ = true; }

 private:
  std::atomic<bool>& stop_;
};

// What a snapshot was taken of: printed, and kept in the segregation document.
struct SnapshotSource {
  std::string what;  // "as placed", "after tap 150"
  std::optional<std::int32_t> taps_done;
  // The configuration measured at the end of tap taps_done (a checkpoint taken at a stop may
  // fall inside a tap: the pile is then moving).
  bool at_tap_boundary = false;
};

void write_outputs(const World& world, const SnapshotArgs& args, const SnapshotSource& source) {
  if (!args.out_path.empty()) {
    write_vtk_snapshot(world, args.out_path);
    std::printf("wrote %s: %d grains %s (t = %.6f s)\n", args.out_path.c_str(), world.body_count(),
                source.what.c_str(), world.time());
  }
  if (!args.segregation_path.empty()) {
    nlohmann::json doc = segregation_to_json(measure_segregation(world));
    doc["time"] = world.time();
    doc["taps_done"] = source.taps_done ? nlohmann::json(*source.taps_done) : nlohmann::json();
    doc["at_tap_boundary"] = source.at_tap_boundary;
    std::ofstream f(args.segregation_path);
    f << doc.dump() << "\n";
    if (!f) throw std::runtime_error("cannot write " + args.segregation_path);
    std::printf("wrote %s: segregation profile %s\n", args.segregation_path.c_str(),
                source.what.c_str());
  }
}

// The configuration of a scene as placed, of a run file's last checkpoint, or of a job
// folder's checkpoint (edwards export; docs/campaign.md).
int snapshot(const SnapshotArgs& args) {
  try {
    const bool is_run =
        args.input.size() > 7 && args.input.compare(args.input.size() - 7, 7, ".sqlite") == 0;
    auto restored = [&](Run& run, std::span<const StoredCheckpoint> newest_first) {
      const Resumption r = run.restore_newest(newest_first);
      if (!r.checkpoint_tap) throw std::runtime_error(args.input + ": no checkpoint to restore");
      const Checkpoint restored_state = run.tapping().checkpoint();
      const bool boundary = restored_state.prepared && restored_state.phase_step == 0;
      write_outputs(run.world(), args,
                    {(boundary ? "after tap " : "inside the tap after tap ") +
                         std::to_string(*r.checkpoint_tap),
                     r.checkpoint_tap, boundary});
      return 0;
    };
    const bool is_folder = std::filesystem::is_directory(args.input);
    if (args.prepared && (is_run || is_folder)) {
      std::fprintf(stderr,
                   "edwards: --prepared: needs a scene file (SCENE.json), not a run or "
                   "folder\n");
      return 2;
    }
    if (is_run) {
      RunFile run_file = RunFile::open(args.input);
      Run run(parse_scene(run_file.scene()));
      return restored(run, run_file.checkpoints());
    }
    if (is_folder) {
      const server::ImportedJob job = server::read_job_folder(args.input);
      std::vector<StoredCheckpoint> newest_first;
      for (const auto& [tap, blob] : job.checkpoints) newest_first.push_back({tap, blob});
      std::sort(newest_first.begin(), newest_first.end(),
                [](const StoredCheckpoint& a, const StoredCheckpoint& b) { return a.tap > b.tap; });
      Run run(parse_scene(nlohmann::json::parse(job.job.scene_json)));
      return restored(run, newest_first);
    }
    const Scene scene = load_scene_file(args.input);
    if (args.prepared) {
      if (scene.protocol.kind == ProtocolKind::kNone) {
        throw SceneError("protocol.kind",
                         "--prepared pours and settles as before the first tap; protocol "
                         "\"none\" has no taps");
      }
      // The same code path as every tapping run: the pile its first tap starts from.
      Run run(scene);
      std::atomic<bool> stop{false};
      StopAtFirstCheckpoint sink(stop);
      TappingOptions options;
      options.sinks.push_back(&sink);
      options.stop = &stop;
      run.tapping().run(options);
      if (!run.tapping().prepared()) throw std::runtime_error(args.input + ": not prepared");
      const bool at_rest = run.tapping().prepared_at_rest().value_or(false);
      write_outputs(run.world(), args,
                    {at_rest ? "prepared (poured and settled, at rest)"
                             : "prepared (poured, settling hit protocol.preparation_time)",
                     0, true});
      return 0;
    }
    const World world = build_world(scene);
    write_outputs(world, args, {"as placed", std::nullopt, false});
    return 0;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "edwards: invalid scene %s: %s\n", args.input.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edwards: %s\n", e.what());
    return 1;
  }
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "Run a scene locally");
  auto* scene = cmd->add_option("scene", args->scene_path, "Scene file (JSON)");
  auto* resume =
      cmd->add_option("--resume", args->resume_path, "Continue an interrupted run (RUN.sqlite)");
  scene->excludes(resume);
  auto* out = cmd->add_option("--out", args->out_path,
                              "Record the run: scene, seed, code version, taps, checkpoints");
  out->excludes(resume);
  cmd->add_option("--csv", args->csv_path, "Write the taps as CSV (tap,phi,phi_left,...)");
  cmd->add_option("--trace", args->trace_path,
                  "Write the trajectory CSV (t,id,x,y,angle,vx,vy,omega); protocol none");
  cmd->add_option("--trace-every", args->trace_every, "Trace every K steps")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--snapshot", args->snapshot_path, "Write the final configuration (.vtp)");
  cmd->add_option("--taps", args->taps,
                  "With --resume: extend the run to N taps in all (more than it asked for); the "
                  "series goes on as if the scene had asked for N from the start")
      ->check(CLI::PositiveNumber)
      ->needs(resume);
  cmd->add_option("--threads", args->threads,
                  "Threads per step (overrides the scene's `threads`; same results for any count)")
      ->check(CLI::Range(1, kMaxThreads));
  cmd->callback([args]() {
    if (args->scene_path.empty() && args->resume_path.empty()) {
      throw CLI::RequiredError("scene or --resume");
    }
    throw CLI::RuntimeError(run_locally(*args));
  });

  auto snap = std::make_shared<SnapshotArgs>();
  CLI::App* s = app.add_subcommand(
      "snapshot",
      "Write a configuration as VTK PolyData (.vtp) and/or its segregation profile (JSON): a "
      "scene as placed, the last checkpoint of a run file, or a job folder's checkpoint");
  s->add_option("input", snap->input, "SCENE.json, RUN.sqlite or a job folder (edwards export)")
      ->required();
  auto* vtp = s->add_option("--out", snap->out_path, "Output .vtp file");
  auto* seg = s->add_option("--segregation", snap->segregation_path,
                            "Output JSON: cumulative small and large grains below each height "
                            "(heights, small_below, large_below; time, taps_done, "
                            "at_tap_boundary)");
  s->add_flag("--prepared", snap->prepared,
              "With a scene: pour and settle it as before its first tap "
              "(taps_done 0), instead of the configuration as placed");
  s->callback([snap, vtp, seg]() {
    if (vtp->count() == 0 && seg->count() == 0) throw CLI::RequiredError("--out or --segregation");
    throw CLI::RuntimeError(snapshot(*snap));
  });
}

}  // namespace edwards::cli
