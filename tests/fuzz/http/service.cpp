#include "tests/fuzz/http/service.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <random>
#include <stdexcept>

#include "engine/experiment/scene.h"
#include "engine/experiment/scene_facts.h"
#include "server/metrics.h"

namespace edwards::fuzz {
namespace {

// The small tapping scene of the integration tests: 30 grains in a 0.1 m box.
constexpr const char* kScene = R"({
  "name": "fuzz", "seed": 11, "box": {"width": 0.1, "height": null},
  "grains": [{"count": 15, "sides": 10, "circumradius": 0.009},
             {"count": 15, "sides": 10, "circumradius": 0.00636}],
  "material": {"young_modulus": 1000, "friction": 0.6, "damping": 0.5, "density": 1.0},
  "time_step": 5e-05, "integrator": "verlet", "gravity": [0, -9.81],
  "protocol": {"kind": "negative_g", "pulse_accel": 15, "pulse_duration": 0.1, "period": 0.5,
               "taps": 120, "settle": "fixed", "preparation_time": 1.0},
  "measure": {"stress": true, "segregation": false,
              "test_volume": {"x": 0.025, "y": 0.015, "size": 0.05}}
})";

constexpr const char* kDirectoryPrefix = "edwards-fuzz-http-";

// The directory of this process's database, removed at exit (the Service itself lives to the
// end: gRPC threads use it until then).
std::filesystem::path g_directory;

void remove_directory() {
  std::error_code ec;
  std::filesystem::remove_all(g_directory, ec);
}

// Directories left by runs that did not exit (a crash, a kill): those whose process is gone.
void remove_stale_directories(const std::filesystem::path& base) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(base, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(kDirectoryPrefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + std::strlen(kDirectoryPrefix), nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::filesystem::remove_all(entry.path(), ec);
    }
  }
}

std::filesystem::path fresh_directory() {
  const std::filesystem::path shm = "/dev/shm";
  const std::filesystem::path base =
      std::filesystem::is_directory(shm) ? shm : std::filesystem::temp_directory_path();
  remove_stale_directories(base);
  g_directory = base / (kDirectoryPrefix + std::to_string(::getpid()));
  std::filesystem::remove_all(g_directory);
  std::filesystem::create_directories(g_directory);
  std::atexit(remove_directory);
  return g_directory;
}

TapRecord tap_record(std::int32_t tap, double phi, bool stress) {
  TapRecord t;
  t.tap = tap;
  t.phi = phi;
  t.phi_left = phi - 0.001;
  t.phi_right = phi + 0.001;
  t.kinetic_energy = 1e-9 * tap;
  t.at_rest = tap % 7 != 0;
  if (stress) t.stress = std::array<double, 4>{0.1 * tap, -0.01, -0.01, 0.2 * tap};
  t.time = 0.5 * tap;
  t.steps = static_cast<std::uint64_t>(tap) * 10000;
  t.relaxation_time = 0.3;
  return t;
}

// The server's limits, with analyses kept small (each input should take milliseconds): the
// default 200 resamples of two seeded series fit, of three do not.
server::Limits limits() {
  server::Limits l;
  l.max_bootstrap = 100;
  l.max_bootstrap_taps = 50'000;
  return l;
}

}  // namespace

Service::Service() : dir_(fresh_directory()), scene_(nlohmann::json::parse(kScene)) {
  store_.emplace((dir_ / "server.sqlite").string());
  seed();
  workers_.emplace(*store_, queue_, 0, stopping_);
  const server::ServiceContext context{*store_, queue_, *workers_, limits(), stopping_};
  jobs_.emplace(context);
  results_.emplace(context);
  grpc::EnableDefaultHealthCheckService(true);
  grpc::ServerBuilder builder;
  builder.RegisterService(&*jobs_);
  builder.RegisterService(&*results_);
  server::add_token_check(builder, auth_);
  grpc_ = builder.BuildAndStart();
  if (!grpc_) throw std::runtime_error("cannot start the in-process gRPC server");
  grpc_->GetHealthCheckService()->SetServingStatus(true);
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  const server::Metrics metrics(*store_, queue_, *workers_);
  gateway_.emplace(grpc_->InProcessChannel(args), context.limits.max_scene_bytes,
                   [metrics] { return metrics.render(); });
}

Service::~Service() {
  gateway_.reset();
  stopping_.store(true);
  queue_.close();
  grpc_->Shutdown();
  grpc_.reset();
  results_.reset();
  jobs_.reset();
  workers_.reset();
  store_.reset();
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}

StoredState Service::state() const { return {store_->count_by_state(), queue_.size()}; }

// Jobs in every state; series that can be analysed (1, 2), too short (3), apart from the
// others (4), constant (5).
void Service::seed() {
  std::mt19937_64 random(5);
  auto add = [&](const std::string& request_id, std::map<std::string, std::string> labels, int taps,
                 double mean, double sigma, bool stress) {
    const std::string scene = scene_.dump();
    const auto [job, inserted] =
        store_->insert_job({"fuzz", scene, request_id, 0, std::move(labels), 120, "fuzz", 1,
                            scene_facts(parse_scene(scene_))});
    std::normal_distribution<double> phi(mean, sigma);
    for (int k = 1; k <= taps; ++k) {
      store_->append_tap(job.id, tap_record(k, sigma > 0.0 ? phi(random) : mean, stress));
    }
    return job.id;
  };
  const auto ended = [&](std::int64_t id, server::JobState state) {
    store_->mark_running(id);
    store_->mark_ended(id, state, state == server::JobState::kFailed ? "time_step: unstable" : "");
  };
  ended(add("", {{"sweep", "a"}}, 120, 0.820, 0.003, true), server::JobState::kSucceeded);
  ended(add("", {{"sweep", "a"}}, 120, 0.816, 0.003, false), server::JobState::kSucceeded);
  ended(add("", {{"sweep", "b"}}, 10, 0.820, 0.003, true), server::JobState::kSucceeded);
  ended(add("", {}, 120, 0.700, 0.002, true), server::JobState::kSucceeded);
  ended(add("", {}, 60, 0.800, 0.0, true), server::JobState::kSucceeded);
  ended(add("", {}, 0, 0.0, 0.0, false), server::JobState::kFailed);
  ended(add("", {}, 3, 0.820, 0.003, true), server::JobState::kCancelled);
  const std::int64_t queued = add("seeded", {{"sweep", "b"}, {"x", ""}}, 0, 0.0, 0.0, false);
  queue_.push(queued, 0);
  store_->mark_running(add("", {}, 5, 0.820, 0.003, true));  // a worker of another server
}

}  // namespace edwards::fuzz
