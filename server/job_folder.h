#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "server/job.h"
#include "server/store.h"

namespace edwards::server {

// A job folder: one job of the store as small files that can be committed to git and imported
// into another store, where an unfinished job resumes (docs/campaign.md):
//   scene.json      the job's scene_json, byte for byte
//   taps.csv        every stored tap (storage/tap_table: TAPS.csv's columns first)
//   checkpoint.bin  the newest checkpoint that decodes; absent when the job has none
//   job.json        the rest: name, request_id, state, seed, priority, labels, taps, code
//                   version, times and runs (which code version measured which taps)
inline constexpr const char* kJobFolderFormat = "edwards-job-folder/1";

// A folder or a request that cannot be used; the message names the file and the field.
class JobFolderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The request_id a job is known by in folders: its own, or for a job submitted without one,
// "job-" and a hash of its scene, seed, code version and creation time.
std::string job_folder_request_id(const JobRecord& job);

struct ExportResult {
  JobRecord job;
  std::int32_t taps = 0;
  std::optional<std::int32_t> checkpoint_tap;
};

// Writes job `id` into the folder `dir`: the files go to a temporary sibling first, which then
// takes the place of `dir` in one rename (the old folder is removed after), so a reader or a
// crash never sees a mixture. Refuses (JobFolderError, nothing changed) an existing `dir` that
// is not empty and not a folder of this job, or that holds more taps than the job (a job
// resumed from an earlier checkpoint measures the later taps again: export it when it has
// caught up).
ExportResult export_job_folder(const Store& store, std::int64_t id, const std::string& dir);

struct ImportResult {
  JobRecord job;
  bool imported = false;  // false: a job with this request_id was there already, unchanged
};

// The job of folder `dir`, checked: the files agree with each other, the taps read exactly and
// the checkpoint fits the scene. State SUCCEEDED, FAILED or CANCELLED as exported; an unfinished
// job (QUEUED or RUNNING) QUEUED, so that edwardsd resumes it from the checkpoint when it
// (re)starts on the store. Throws JobFolderError naming the file and field.
ImportedJob read_job_folder(const std::string& dir);

// Stores `job` (read_job_folder(dir)) with its taps, summary, checkpoint and runs in one
// transaction. A job of that request_id already stored is left as it is, unless it has
// another scene: then JobFolderError (two jobs under one identity), the store unchanged.
ImportResult store_job_folder(Store& store, const ImportedJob& job, const std::string& dir);

// store_job_folder(store, read_job_folder(dir), dir).
ImportResult import_job_folder(Store& store, const std::string& dir);

}  // namespace edwards::server
