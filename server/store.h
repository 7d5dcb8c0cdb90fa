#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/experiment/tap_record.h"
#include "server/job.h"
#include "storage/sqlite.h"

namespace edwards::server {

struct NewJob {
  std::string name;
  std::string scene_json;
  std::string request_id;  // empty: none
  std::int32_t priority = 0;
  std::map<std::string, std::string> labels;
  std::int32_t taps_total = 0;
  std::string code_version;  // the edwards that runs (or ran) it
  std::uint64_t seed = 1;    // the scene's seed
  SceneFacts facts;          // scene_facts of the scene
};

// A job stored whole by Store::import_job: one that ran elsewhere (the run file of `edwards task`
// or `edwards run --out`: ended, no checkpoints) or a job folder of `edwards export` (an
// unfinished one QUEUED with its checkpoint, which a worker resumes from).
struct ImportedJob {
  NewJob job;
  JobState state = JobState::kSucceeded;
  std::string error_message;
  std::int64_t created_ms = 0;
  std::int64_t started_ms = 0;   // 0: never started
  std::int64_t finished_ms = 0;  // 0: not known
  std::vector<TapRecord> taps;
  std::vector<std::pair<std::int32_t, std::string>> checkpoints;  // (tap, blob)
  std::vector<JobRun> runs;
};

// Everything the store holds about one job, read in one transaction (so the checkpoints never
// run ahead of the taps): what `edwards export` writes out.
struct StoredJob {
  JobRecord record;
  std::vector<TapRecord> taps;
  std::vector<std::pair<std::int32_t, std::string>> checkpoints;  // newest first
  std::vector<JobRun> runs;                                       // by first tap
};

struct JobFilter {
  std::optional<JobState> state;
  std::string label_key;                   // empty: any labels
  std::optional<std::string> label_value;  // absent: the key alone must be present
};

// The server's SQLite database, the one source of truth for jobs, taps, checkpoints and
// per-job summaries. WAL with a busy timeout; schema versioned by PRAGMA user_version and
// brought up to date by migrate() on open. One writer path: every write goes through the one
// writer connection under `write_mutex_`; reads borrow a read-only connection from a pool of at
// most kReadersMax (opened when first needed, then reused), which WAL lets run beside the
// writer. Each write that changes a job bumps that job's change count and wakes wait_for_change.
// Thread-safe.
//
// Schema (user_version 6; version 5 lacked jobs.protocol, test_area and grains, version 4 also
// cached analyses as JSON documents, version 3 also lacked job_runs, version 2 also
// jobs.code_version and jobs.seed, version 1 also analysis_cache):
//   jobs(id INTEGER PRIMARY KEY, name, state, scene_json, request_id UNIQUE (NULL: none),
//        priority, labels JSON object, created_ms, started_ms, finished_ms, error_message,
//        taps_total, taps_done, code_version ('' for jobs older than version 3),
//        seed (uint64 as its int64 bit pattern), protocol, test_area, grains (SceneFacts;
//        NULL for an older job whose scene the migration could not parse))
//   taps(job_id, tap, phi, phi_left, phi_right, kinetic_energy, at_rest, sxx, sxy, syx, syy,
//        segregation JSON, time, steps, relaxation_time; PRIMARY KEY (job_id, tap))
//   checkpoints(job_id, tap, blob, created_ms; PRIMARY KEY (job_id, tap)): the newest 2
//   job_summaries(job_id PRIMARY KEY, n, mean, std, mean_lo, mean_hi, std_lo, std_hi, last_phi)
//   analysis_cache(key TEXT PRIMARY KEY, analysis BLOB, created_ms): the newest kAnalysesKept
//   job_runs(job_id, first_tap, code_version, started_ms, stopped_ms (NULL: not recorded);
//            PRIMARY KEY (job_id, first_tap)): which edwards measured which taps
class Store {
 public:
  static constexpr int kSchemaVersion = 6;
  // 'EDWS': an edwardsd database (a run file is 'EDWD').
  static constexpr std::int32_t kApplicationId = 0x45445753;
  static constexpr int kCheckpointsKept = 2;
  static constexpr int kAnalysesKept = 100;
  // Read-only connections kept open; a read beyond them waits for one to be returned.
  static constexpr int kReadersMax = 6;

  // Opens or creates the database and migrates it to kSchemaVersion. Refuses a foreign
  // SQLite file and one written by a newer schema.
  explicit Store(const std::string& path);

  const std::string& path() const { return path_; }

  // Inserts a QUEUED job. With a request_id that is already stored, inserts nothing and
  // returns that job; `.second` says whether the job is new.
  std::pair<JobRecord, bool> insert_job(const NewJob& job);
  // Stores a job with all its taps, their summary, its checkpoints and runs in one
  // transaction: all of it or, on an error, nothing. With a request_id already stored, stores
  // nothing and returns that job; `.second` says whether the job is new.
  std::pair<JobRecord, bool> import_job(const ImportedJob& job);
  std::optional<JobRecord> job(std::int64_t id) const;
  std::optional<StoredJob> stored_job(std::int64_t id) const;
  // Jobs with id > after_id in id order (submission order), at most `limit`.
  std::vector<JobRecord> list_jobs(const JobFilter& filter, std::int64_t after_id, int limit) const;
  // Number of jobs in each state (states without jobs are absent).
  std::map<JobState, std::int64_t> count_by_state() const;
  std::optional<JobRecord> job_by_request_id(const std::string& request_id) const;
  // Queued jobs as (id, priority), in the order a worker should take them.
  std::vector<std::pair<std::int64_t, std::int32_t>> queued_jobs() const;

  // Start of the server: jobs left RUNNING by a killed or stopped server become QUEUED.
  // Returns their ids.
  std::vector<std::int64_t> requeue_running();
  void mark_running(std::int64_t id);  // started_ms is kept from the first start
  // mark_queued and mark_ended also record when the job's current run stopped.
  void mark_queued(std::int64_t id);
  void mark_ended(std::int64_t id, JobState state, const std::string& error_message = "");
  // More taps for a SUCCEEDED job (ExtendJob): its scene (scene_with_more_taps of the stored
  // one) and taps_total replaced, back to QUEUED, in one transaction. False, changing nothing,
  // when the job is not SUCCEEDED (any more).
  bool extend_job(std::int64_t id, const std::string& scene_json, std::int32_t taps_total);
  // A worker starts measuring the job from `first_tap` with this code version: runs from that
  // tap on (whose taps were deleted by truncate_taps_after) are replaced by this one.
  void start_run(std::int64_t id, std::int32_t first_tap, const std::string& code_version);

  // Inserts the tap, updates taps_done and the summary, in one transaction.
  void append_tap(std::int64_t id, const TapRecord& tap);
  // Stores a checkpoint and keeps only the newest kCheckpointsKept of the job.
  void save_checkpoint(std::int64_t id, std::int32_t tap, const std::string& blob);
  // The job's checkpoints, newest first: (tap, blob).
  std::vector<std::pair<std::int32_t, std::string>> checkpoints(std::int64_t id) const;
  // Deletes the taps and checkpoints after `tap` (a job resumed from the checkpoint of `tap`
  // measures them again) and recomputes taps_done and the summary.
  void truncate_taps_after(std::int64_t id, std::int32_t tap);

  // Served analyses (bytes: edwardsd's serialized edwards.v1.Analysis) by the text of their
  // inputs (jobs, taps counted, options).
  std::optional<std::string> cached_analysis(const std::string& key) const;
  void cache_analysis(const std::string& key, const std::string& analysis);

  // Taps with number > after_tap, in order; limit <= 0: all.
  std::vector<TapRecord> taps(std::int64_t id, std::int32_t after_tap, int limit) const;

  // How many committed writes have changed job `id` (taps, state, truncation) in this process.
  std::uint64_t change_count(std::int64_t id) const;
  // Waits until change_count(id) differs from `seen`, wake_all() is called, or `timeout`
  // passes; returns the change count then.
  std::uint64_t wait_for_change(std::int64_t id, std::uint64_t seen,
                                std::chrono::milliseconds timeout) const;
  // Wakes every wait_for_change (server shutdown).
  void wake_all();

  // Connections opened by the read pool so far (at most kReadersMax; for tests).
  int readers_opened() const;

 private:
  // A read-only connection borrowed from the pool, given back when destroyed.
  class Reader {
   public:
    Reader(const Store& store, std::unique_ptr<sqlite::Database> db)
        : store_(&store), db_(std::move(db)) {}
    Reader(const Reader&) = delete;
    Reader& operator=(const Reader&) = delete;
    ~Reader();
    sqlite::Database& operator*() const { return *db_; }
    sqlite::Database* operator->() const { return db_.get(); }

   private:
    const Store* store_;
    std::unique_ptr<sqlite::Database> db_;
  };
  Reader reader() const;
  void changed(std::int64_t id);
  void changed(const std::vector<std::int64_t>& ids);
  // The helpers below write with the writer connection: the caller holds write_mutex_ inside a
  // transaction.
  std::optional<std::int64_t> id_of_request(const std::string& request_id);
  std::int64_t insert_job_row(const NewJob& job, JobState state, std::int64_t created_ms);
  void insert_tap(std::int64_t id, const TapRecord& tap);
  void update_summary(std::int64_t id);
  void insert_checkpoint(std::int64_t id, std::int32_t tap, const std::string& blob,
                         std::int64_t created_ms);
  void stop_current_run(std::int64_t id);

  std::string path_;
  std::mutex write_mutex_;
  sqlite::Database writer_;

  mutable std::mutex pool_mutex_;
  mutable std::condition_variable pool_returned_;
  mutable std::vector<std::unique_ptr<sqlite::Database>> idle_readers_;
  mutable int readers_open_ = 0;

  mutable std::mutex change_mutex_;
  mutable std::condition_variable change_cv_;
  std::map<std::int64_t, std::uint64_t> changes_;
  std::uint64_t wakes_ = 0;  // wake_all() calls
};

}  // namespace edwards::server
