#pragma once

#include <string>

#include "server/job_queue.h"
#include "server/store.h"
#include "server/worker_pool.h"

namespace edwards::server {

// GET /metrics in the Prometheus text format (version 0.0.4): jobs by state, queue length,
// running jobs, taps and particle-steps done by this process (counters) and their current
// rates (gauges).
class Metrics {
 public:
  Metrics(const Store& store, const JobQueue& queue, const WorkerPool& workers)
      : store_(store), queue_(queue), workers_(workers) {}
  std::string render() const;

 private:
  const Store& store_;
  const JobQueue& queue_;
  const WorkerPool& workers_;
};

}  // namespace edwards::server
