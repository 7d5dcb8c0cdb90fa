#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "server/job_queue.h"
#include "server/store.h"

namespace edwards::server {

// What a worker knows about its running job beyond the store: the speed of the engine.
struct LiveProgress {
  double steps_per_second = 0.0;
  double estimated_seconds_left = 0.0;  // 0 until a tap is done in this process
};

// Work done by this process since it started, for /metrics.
struct WorkTotals {
  std::uint64_t taps = 0;            // taps committed
  std::uint64_t particle_steps = 0;  // integration steps x bodies
  int running = 0;                   // jobs running now
  double taps_per_second = 0.0;      // summed over the running jobs, since each (re)started
  double particle_steps_per_second = 0.0;
};

// `workers` threads, each taking the next job of the queue and running the engine on it
// (TappingRun) with a sink that commits every tap and checkpoint to the store. A job resumes
// from its newest usable checkpoint; taps stored after that checkpoint are deleted first and
// measured again, so the series is the one of an uninterrupted run.
class WorkerPool {
 public:
  // `stop` (set on SIGTERM) makes running jobs checkpoint and go back to QUEUED. `nice` > 0:
  // the worker threads run at that nice value (Linux: per thread), below the RPC threads.
  WorkerPool(Store& store, JobQueue& queue, int workers, const std::atomic<bool>& stop,
             int nice = 0);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Asks a job taken by a worker to end at its next tap boundary (state CANCELLED). Also
  // covers a job between queue and start: the worker sees the request before running it.
  void request_cancel(std::int64_t id);
  std::optional<LiveProgress> progress(std::int64_t id) const;
  WorkTotals totals() const;
  // Waits for every worker; call after `stop` is set and the queue is closed.
  void join();

 private:
  struct Running {
    std::atomic<bool> cancel{false};
    std::atomic<std::uint64_t> steps{0};  // world.step_count(), copied by the worker
    std::uint64_t counted_steps = 0;      // steps already added to particle_steps_ (worker only)
    int bodies = 0;
    std::atomic<std::int32_t> taps_this_run{0};
    std::uint64_t start_steps = 0;
    std::int32_t taps_left_at_start = 0;
    std::chrono::steady_clock::time_point start;
  };

  void work();
  void run_job(std::int64_t id);
  // Called by the worker of `r` with the world's step count.
  void count_steps(Running& r, std::uint64_t steps);

  Store& store_;
  JobQueue& queue_;
  const std::atomic<bool>& stop_;
  mutable std::mutex mutex_;
  std::map<std::int64_t, std::shared_ptr<Running>> running_;
  std::set<std::int64_t> cancel_requested_;
  std::atomic<std::uint64_t> taps_{0};
  std::atomic<std::uint64_t> particle_steps_{0};
  std::vector<std::thread> threads_;
};

}  // namespace edwards::server
