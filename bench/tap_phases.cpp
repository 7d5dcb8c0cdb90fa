// Where a tap's steps and time go: excitation (pulse or turn), flight (until the pile's
// contacts are back), impact (until the motion has died down to a few times the rest speed),
// relaxation (until the rest check that ends the tap), and what the measurements and the
// stored results (a tap row, a checkpoint in a run file) cost.
//   build/bin/tap_phases SCENE.json [TAPS] [THREADS]
// The scene's preparation runs first and is not counted; each tap is sampled at every step.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/experiment/build_world.h"
#include "engine/experiment/checkpoint.h"
#include "engine/experiment/measurement.h"
#include "engine/experiment/protocol.h"
#include "engine/experiment/tapping.h"
#include "engine/version.h"
#include "storage/run_file.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Sample {
  double wall = 0.0;       // s since the previous sample
  double rms_speed = 0.0;  // m/s
  int contacts = 0;
  std::uint64_t step = 0;
  double phi = -1.0;  // every rest window after the excitation, else -1
};

const char* const kPhase[] = {"excitation", "flight", "impact", "relaxation"};

}  // namespace

int main(int argc, char** argv) {
  using namespace edwards;
  if (argc < 2) {
    std::fprintf(stderr, "usage: tap_phases SCENE.json [TAPS] [THREADS]\n");
    return 2;
  }
  Scene scene = load_scene_file(argv[1]);
  scene.protocol.taps = argc > 2 ? std::atoi(argv[2]) : 3;
  scene.threads = argc > 3 ? std::atoi(argv[3]) : 1;
  World world = build_world(scene);
  TappingRun run(scene, world);
  double mass = 0.0;
  for (int i = 0; i < world.body_count(); ++i) mass += world.shape(i).mass;

  std::vector<Sample> samples;
  std::vector<std::size_t> tap_end;  // index into samples after each tap
  std::vector<double> tap_phi;       // as measured at the end of each tap
  const TestVolume square = test_volume_of(scene);
  const auto window =
      static_cast<std::size_t>(std::llround(scene.protocol.rest_window / scene.time_step));
  const auto excitation_steps =
      static_cast<std::size_t>(std::llround(excitation_duration(scene.protocol) / scene.time_step));
  auto last = Clock::now();
  bool tapping = false;
  int rest_contacts = 0;
  TappingOptions options;
  options.progress_every = 1;
  options.on_progress = [&] {
    const auto now = Clock::now();
    if (!tapping && run.prepared()) {
      tapping = true;
      rest_contacts = world.touching_contact_count();
    }
    if (tapping) {
      samples.push_back(Sample{std::chrono::duration<double>(now - last).count(),
                               std::sqrt(2.0 * world.kinetic_energy() / mass),
                               world.touching_contact_count(), world.step_count()});
      const std::size_t in_tap = samples.size() - (tap_end.empty() ? 0 : tap_end.back());
      if (in_tap > excitation_steps && (in_tap - excitation_steps) % window == 0) {
        samples.back().phi = measure_volume_fraction(world, square).phi;
      }
    }
    last = Clock::now();  // the sampling itself is not counted
  };
  options.on_tap = [&](const TapRecord& t) {
    tap_end.push_back(samples.size());
    tap_phi.push_back(t.phi);
  };
  run.run(options);

  const double dt = scene.time_step;
  const auto excitation =
      static_cast<std::size_t>(std::llround(excitation_duration(scene.protocol) / dt));
  double steps[4] = {};
  double wall[4] = {};
  std::size_t begin = 0;
  for (std::size_t end : tap_end) {
    // Flight ends when 90 % of the contacts at rest are back, impact when the rms speed has
    // fallen below 10 rest speeds for good.
    std::size_t flight_end = begin + excitation;
    while (flight_end < end && samples[flight_end].contacts < 0.9 * rest_contacts) ++flight_end;
    std::size_t impact_end = end;
    while (impact_end > flight_end &&
           samples[impact_end - 1].rms_speed < 10.0 * scene.protocol.rest_speed) {
      --impact_end;
    }
    for (std::size_t k = begin; k < end; ++k) {
      const int phase = k < begin + excitation ? 0 : k < flight_end ? 1 : k < impact_end ? 2 : 3;
      steps[phase] += 1.0;
      wall[phase] += samples[k].wall;
    }
    begin = end;
  }
  const double taps = static_cast<double>(tap_end.size());
  double total_steps = 0.0;
  double total_wall = 0.0;
  for (int p = 0; p < 4; ++p) {
    total_steps += steps[p];
    total_wall += wall[p];
  }
  std::printf("%s: %d grains, %d threads, %zu taps, %d contacts at rest\n", scene.name.c_str(),
              world.body_count(), scene.threads, tap_end.size(), rest_contacts);
  std::printf("%-11s %12s %9s %12s %9s %16s\n", "phase", "steps/tap", "share", "wall s/tap",
              "share", "particle-steps/s");
  for (int p = 0; p < 4; ++p) {
    std::printf("%-11s %12.0f %8.1f%% %12.3f %8.1f%% %16.3g\n", kPhase[p], steps[p] / taps,
                100.0 * steps[p] / total_steps, wall[p] / taps, 100.0 * wall[p] / total_wall,
                wall[p] > 0 ? steps[p] * world.body_count() / wall[p] : 0.0);
  }
  std::printf("%-11s %12.0f %9s %12.3f %9s %16.3g\n", "tap", total_steps / taps, "",
              total_wall / taps, "", total_steps * world.body_count() / total_wall);

  // How early phi is final: |phi - phi at the end of the tap| and the rms speed at each rest
  // window after the excitation, averaged over the taps that lasted that long.
  std::printf("after the excitation: mean |phi - phi measured| and rms speed (taps)\n");
  for (std::size_t w = 1;; ++w) {
    double dphi = 0.0;
    double speed = 0.0;
    int count = 0;
    std::size_t start = 0;
    for (std::size_t t = 0; t < tap_end.size(); ++t) {
      const std::size_t k = start + excitation_steps + w * window - 1;
      if (k < tap_end[t] && samples[k].phi >= 0.0) {
        dphi += std::abs(samples[k].phi - tap_phi[t]);
        speed += samples[k].rms_speed;
        ++count;
      }
      start = tap_end[t];
    }
    if (count == 0) break;
    std::printf("  %5.2f s  %10.2e  %10.2e m/s  (%d)\n", static_cast<double>(w * window) * dt,
                dphi / count, speed / count, count);
  }

  // The measurements at the state of the last tap: phi at every rest check (one per
  // rest_window during the relaxation), stress and the rest (kinetic energy) once per tap.
  constexpr int kRepeats = 200;
  auto t0 = Clock::now();
  double sink = 0.0;
  for (int k = 0; k < kRepeats; ++k) sink += measure_volume_fraction(world, square).phi;
  const double phi_cost = std::chrono::duration<double>(Clock::now() - t0).count() / kRepeats;
  t0 = Clock::now();
  for (int k = 0; k < kRepeats; ++k) sink += world.kinetic_energy();
  const double ke_cost = std::chrono::duration<double>(Clock::now() - t0).count() / kRepeats;
  t0 = Clock::now();
  for (int k = 0; k < kRepeats; ++k) sink += measure_stress(world, square)[3];
  const double stress_cost = std::chrono::duration<double>(Clock::now() - t0).count() / kRepeats;
  // A rest check is phi and the kinetic energy; the tap's measurement adds the stress.
  const double checks = (steps[1] + steps[2] + steps[3]) / taps * dt / scene.protocol.rest_window;
  const double measuring = checks * (phi_cost + ke_cost) + phi_cost + ke_cost + stress_cost;
  std::printf(
      "measuring: phi %.1f us, kinetic energy %.1f us, stress %.1f us; %.0f rest checks "
      "per tap: %.4f s per tap = %.2f %% of the tap%s\n",
      1e6 * phi_cost, 1e6 * ke_cost, 1e6 * stress_cost, checks, measuring,
      100.0 * measuring / (total_wall / taps), sink == 0.0 ? " " : "");

  // What storing costs: a tap row (one SQLite transaction each, as runs commit every tap) and a
  // checkpoint (the run's state encoded, written with the older ones pruned, every
  // scene.checkpoint_every taps), into a run file in the temporary folder.
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("tap_phases_" + std::to_string(::getpid()) + ".sqlite"))
                               .string();
  double tap_cost = 0.0;
  double checkpoint_cost = 0.0;
  std::size_t checkpoint_bytes = 0;
  {
    RunFile file = RunFile::create(path, scene.source, scene.seed, version_string());
    constexpr int kStores = 20;
    TapRecord row;
    row.phi = tap_phi.empty() ? 0.0 : tap_phi.back();
    row.stress = std::array<double, 4>{1.0, 2.0, 3.0, 4.0};
    t0 = Clock::now();
    for (int k = 1; k <= kStores; ++k) {
      row.tap = k;
      file.on_tap(row);
    }
    tap_cost = std::chrono::duration<double>(Clock::now() - t0).count() / kStores;
    t0 = Clock::now();
    for (int k = 1; k <= kStores; ++k) {
      const std::string blob = encode_checkpoint(run.checkpoint());
      checkpoint_bytes = blob.size();
      file.on_checkpoint(k, blob);
    }
    checkpoint_cost = std::chrono::duration<double>(Clock::now() - t0).count() / kStores;
  }
  RunFile::remove(path);
  const double per_tap = tap_cost + checkpoint_cost / scene.checkpoint_every;
  std::printf(
      "storing: a tap row %.2f ms, a checkpoint (%zu bytes) %.2f ms every %d taps: %.4f s per "
      "tap = %.3f %% of the tap\n",
      1e3 * tap_cost, checkpoint_bytes, 1e3 * checkpoint_cost, scene.checkpoint_every, per_tap,
      100.0 * per_tap / (total_wall / taps));
  return 0;
}
