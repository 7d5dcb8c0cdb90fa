#include "server/metrics.h"

#include <cstdio>

namespace edwards::server {
namespace {

void metric(std::string& out, const char* name, const char* type, const char* help) {
  out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n";
}

std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

}  // namespace

std::string Metrics::render() const {
  const auto counts = store_.count_by_state();
  const WorkTotals work = workers_.totals();
  std::string out;
  metric(out, "edwards_jobs", "gauge", "Jobs in the database by state.");
  for (const JobState s : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded,
                           JobState::kFailed, JobState::kCancelled}) {
    const auto it = counts.find(s);
    out += "edwards_jobs{state=\"" + std::string(to_string(s)) + "\"} " +
           std::to_string(it == counts.end() ? 0 : it->second) + "\n";
  }
  metric(out, "edwards_queue_length", "gauge", "Jobs waiting for a worker.");
  out += "edwards_queue_length " + std::to_string(queue_.size()) + "\n";
  metric(out, "edwards_running_jobs", "gauge", "Jobs running on a worker now.");
  out += "edwards_running_jobs " + std::to_string(work.running) + "\n";
  metric(out, "edwards_taps_total", "counter", "Taps committed since the server started.");
  out += "edwards_taps_total " + std::to_string(work.taps) + "\n";
  metric(out, "edwards_particle_steps_total", "counter",
         "Integration steps times bodies since the server started.");
  out += "edwards_particle_steps_total " + std::to_string(work.particle_steps) + "\n";
  metric(out, "edwards_taps_per_second", "gauge", "Taps per second over the running jobs.");
  out += "edwards_taps_per_second " + number(work.taps_per_second) + "\n";
  metric(out, "edwards_particle_steps_per_second", "gauge",
         "Particle-steps per second over the running jobs.");
  out += "edwards_particle_steps_per_second " + number(work.particle_steps_per_second) + "\n";
  return out;
}

}  // namespace edwards::server
