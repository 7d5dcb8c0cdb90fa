#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "engine/experiment/scene_facts.h"

namespace edwards {
struct Scene;
}

namespace edwards::server {

// The life of a job: QUEUED -> RUNNING -> SUCCEEDED | FAILED | CANCELLED. A RUNNING job whose
// server stops (SIGTERM, kill -9) goes back to QUEUED and resumes from its last checkpoint.
enum class JobState { kQueued, kRunning, kSucceeded, kFailed, kCancelled };

// "QUEUED", "RUNNING", ...: the names of the API's enum, also stored in the database.
std::string_view to_string(JobState state);
std::optional<JobState> job_state_from_string(std::string_view name);
inline bool is_terminal(JobState s) {
  return s == JobState::kSucceeded || s == JobState::kFailed || s == JobState::kCancelled;
}

// Label keys and values as in Google Cloud: up to 63 lowercase letters, digits, '_' and '-'
// (which also keeps them safe inside the store's JSON paths); keys are not empty.
bool valid_label_text(const std::string& s, bool allow_empty);

// Statistics of the phi series stored so far (textbook 95 % intervals; 0 below two taps).
struct JobSummary {
  std::int32_t n = 0;
  double mean = 0.0;
  double std = 0.0;
  double mean_lo = 0.0, mean_hi = 0.0;
  double std_lo = 0.0, std_hi = 0.0;
  double last_phi = 0.0;
};

// The job's scene facts (engine/experiment/scene_facts.h), stored with it at submit, merge and
// import (schema version 6 filled them for older jobs).
using edwards::scene_facts;
using edwards::SceneFacts;

// One row of the jobs table with its summary. Times in milliseconds since the Unix epoch,
// 0 when not reached.
struct JobRecord {
  std::int64_t id = 0;
  std::string name;  // the scene's name
  JobState state = JobState::kQueued;
  std::string scene_json;
  std::string request_id;  // empty: none
  std::int32_t priority = 0;
  std::map<std::string, std::string> labels;
  std::int64_t created_ms = 0;
  std::int64_t started_ms = 0;
  std::int64_t finished_ms = 0;
  std::string error_message;
  std::int32_t taps_total = 0;
  std::int32_t taps_done = 0;
  JobSummary summary;
  std::string code_version;  // edwards version_string() that ran it; empty before schema 3
  std::uint64_t seed = 1;    // the scene's seed
  // Absent for a job stored before version 6 whose scene this edwards cannot parse.
  std::optional<SceneFacts> facts;
};

// One run of a job by a worker: the edwards version that measured its taps from `first_tap`
// until the next run's first tap (or the job's last tap). A run stopped inside a tap leaves
// that tap to the next run, which finishes it.
struct JobRun {
  std::int32_t first_tap = 1;
  std::string code_version;
  std::int64_t started_ms = 0;
  std::int64_t stopped_ms = 0;  // 0: not recorded (still running, or the server was killed)
};

}  // namespace edwards::server
