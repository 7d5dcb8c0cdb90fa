#include "server/worker_pool.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <exception>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "engine/experiment/checkpoint.h"
#include "engine/experiment/run.h"
#include "engine/experiment/scene.h"
#include "engine/experiment/tapping.h"
#include "engine/version.h"
#include "server/job_run_store.h"
#include "server/log.h"

namespace edwards::server {
namespace {

std::string job_label(std::int64_t id) { return "job " + std::to_string(id); }

}  // namespace

WorkerPool::WorkerPool(Store& store, JobQueue& queue, int workers, const std::atomic<bool>& stop,
                       int nice)
    : store_(store), queue_(queue), stop_(stop) {
  for (int i = 0; i < workers; ++i) {
    threads_.emplace_back([this, nice] {
      // On Linux PRIO_PROCESS with a thread id sets that thread's nice value alone.
      if (nice > 0 &&
          setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), nice) != 0) {
        log_line("cannot set the workers' nice value to " + std::to_string(nice));
      }
      work();
    });
  }
}

WorkerPool::~WorkerPool() { join(); }

void WorkerPool::join() {
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
}

void WorkerPool::request_cancel(std::int64_t id) {
  std::lock_guard lock(mutex_);
  if (const auto it = running_.find(id); it != running_.end()) {
    it->second->cancel.store(true);
  } else {
    cancel_requested_.insert(id);
  }
}

std::optional<LiveProgress> WorkerPool::progress(std::int64_t id) const {
  std::lock_guard lock(mutex_);
  const auto it = running_.find(id);
  if (it == running_.end() || it->second->bodies == 0) return std::nullopt;
  const Running& r = *it->second;
  LiveProgress p;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
  if (wall > 0.0) p.steps_per_second = static_cast<double>(r.steps.load() - r.start_steps) / wall;
  const std::int32_t taps = r.taps_this_run.load();
  if (taps > 0) p.estimated_seconds_left = wall / taps * (r.taps_left_at_start - taps);
  return p;
}

WorkTotals WorkerPool::totals() const {
  WorkTotals t;
  t.taps = taps_.load();
  t.particle_steps = particle_steps_.load();
  std::lock_guard lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  for (const auto& [id, r] : running_) {
    ++t.running;
    const double wall = std::chrono::duration<double>(now - r->start).count();
    if (wall <= 0.0 || r->bodies == 0) continue;  // not started yet
    t.taps_per_second += r->taps_this_run.load() / wall;
    t.particle_steps_per_second +=
        static_cast<double>(r->steps.load() - r->start_steps) * r->bodies / wall;
  }
  return t;
}

void WorkerPool::count_steps(Running& r, std::uint64_t steps) {
  r.steps.store(steps);
  particle_steps_.fetch_add((steps - r.counted_steps) * static_cast<std::uint64_t>(r.bodies));
  r.counted_steps = steps;
}

void WorkerPool::work() {
  while (!stop_.load()) {
    const std::optional<std::int64_t> id = queue_.pop();
    if (!id) return;
    run_job(*id);
  }
}

void WorkerPool::run_job(std::int64_t id) {
  auto running = std::make_shared<Running>();
  {
    std::lock_guard lock(mutex_);
    if (cancel_requested_.erase(id) != 0) {
      store_.mark_ended(id, JobState::kCancelled);
      log_line(job_label(id) + ": cancelled before it started");
      return;
    }
    running_[id] = running;
  }
  try {
    const std::optional<JobRecord> record = store_.job(id);
    if (!record) throw std::runtime_error("not in the store");
    Run run(parse_scene(nlohmann::json::parse(record->scene_json)));
    const Scene& scene = run.scene();
    World& world = run.world();
    TappingRun& tapping = run.tapping();
    JobRunStore job_store(store_, id);
    const Resumption resumption = run.resume_from(job_store);
    for (const std::string& why : resumption.unusable) {
      log_line(job_label(id) + ": unusable checkpoint (" + why + "), tried an older one");
    }
    const bool resumed = tapping.taps_done() > 0 || tapping.prepared();
    store_.start_run(id, tapping.taps_done() + 1, version_string());
    store_.mark_running(id);
    {
      // progress() and totals() read these under the lock; bodies != 0 marks them set.
      std::lock_guard lock(mutex_);
      running->start = std::chrono::steady_clock::now();
      running->start_steps = running->counted_steps = world.step_count();
      running->steps.store(world.step_count());
      running->taps_left_at_start = scene.protocol.taps - tapping.taps_done();
      running->bodies = world.body_count();
    }
    log_line(job_label(id) +
             (resumed ? ": resumed from tap " + std::to_string(tapping.taps_done()) : ": started") +
             " (" + std::to_string(scene.protocol.taps) + " taps, " +
             std::to_string(world.body_count()) + " bodies)");

    TappingOptions options;
    options.sinks.push_back(&job_store);
    options.stop = &stop_;
    options.cancel = &running->cancel;
    options.on_tap = [this, &running, &world](const TapRecord&) {
      count_steps(*running, world.step_count());
      running->taps_this_run.fetch_add(1);
      taps_.fetch_add(1);
    };
    options.on_progress = [this, &running, &world] { count_steps(*running, world.step_count()); };
    switch (tapping.run(options)) {
      // Logged before the state is stored: whoever sees the job ended finds the line in the log.
      case RunOutcome::kFinished:
        log_line(job_label(id) + ": finished, " + std::to_string(tapping.taps_done()) + " taps");
        store_.mark_ended(id, JobState::kSucceeded);
        break;
      case RunOutcome::kCancelled:
        log_line(job_label(id) + ": cancelled after tap " + std::to_string(tapping.taps_done()));
        store_.mark_ended(id, JobState::kCancelled);
        break;
      case RunOutcome::kStopped:
        store_.mark_queued(id);
        log_line(job_label(id) + ": stopped after tap " + std::to_string(tapping.taps_done()) +
                 ", checkpointed, queued for the next start");
        break;
    }
  } catch (const std::exception& e) {
    log_line(job_label(id) + ": failed: " + e.what());
    try {
      store_.mark_ended(id, JobState::kFailed, e.what());
    } catch (const std::exception& e2) {
      log_line(job_label(id) + ": could not record the failure: " + e2.what());
    }
  }
  std::lock_guard lock(mutex_);
  running_.erase(id);
}

}  // namespace edwards::server
