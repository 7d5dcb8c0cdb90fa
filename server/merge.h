#pragma once

#include <map>
#include <string>

#include "server/job.h"
#include "server/store.h"

namespace edwards::server {

struct MergeResult {
  JobRecord job;
  bool imported = false;  // false: the file had been merged before, `job` is that job
};

// Imports the run file at `path` (of `edwards task` or `edwards run --out`) as one ended job of
// the store: its scene, seed and code version, every tap bit for bit, the summary, state
// SUCCEEDED (finished) or FAILED (failed, with its message). An unfinished run ("running") is
// refused. Labels: source=merge, sweep_index=I for a task file task-I.sqlite, then `labels`.
// Idempotent: the job's request_id is derived from the run's identity (scene, seed, code
// version, creation time), so merging a file, or a copy of it, again imports nothing. Atomic:
// one transaction. Throws std::runtime_error; the store is then unchanged.
MergeResult merge_run_file(Store& store, const std::string& path,
                           const std::map<std::string, std::string>& labels = {});

// "merge-" and 16 hex digits: the request_id of a merged run, from its identity.
std::string merge_request_id(const std::string& scene_json, std::uint64_t seed,
                             const std::string& code_version, const std::string& created_at);

}  // namespace edwards::server
