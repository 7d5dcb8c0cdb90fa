#include "server/store.h"

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "engine/analysis/stats.h"
#include "engine/experiment/scene.h"
#include "storage/segregation_json.h"
#include "storage/tap_row.h"

namespace edwards::server {
namespace {

// WAL: readers (RPCs) never block the writer, and a killed server leaves a consistent file.
// synchronous = FULL: each tap's commit is fsync'ed; at one commit per tap it costs nothing.
constexpr const char* kConnectionPragmas =
    "PRAGMA journal_mode = WAL;"
    "PRAGMA synchronous = FULL;"
    "PRAGMA foreign_keys = ON;";
constexpr int kBusyTimeoutMs = 10000;

const std::string kSchemaV1 = std::string(R"sql(
CREATE TABLE jobs (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  state TEXT NOT NULL
    CHECK (state IN ('QUEUED', 'RUNNING', 'SUCCEEDED', 'FAILED', 'CANCELLED')),
  scene_json TEXT NOT NULL,
  request_id TEXT UNIQUE,
  priority INTEGER NOT NULL DEFAULT 0,
  labels TEXT NOT NULL DEFAULT '{}',
  created_ms INTEGER NOT NULL,
  started_ms INTEGER,
  finished_ms INTEGER,
  error_message TEXT NOT NULL DEFAULT '',
  taps_total INTEGER NOT NULL,
  taps_done INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX jobs_by_state ON jobs (state, priority DESC, id);
CREATE TABLE taps (
  job_id INTEGER NOT NULL REFERENCES jobs (id),
  tap INTEGER NOT NULL,)sql") +
                              kTapValueColumnsSql + R"sql(,
  PRIMARY KEY (job_id, tap)
) WITHOUT ROWID;
CREATE TABLE checkpoints (
  job_id INTEGER NOT NULL REFERENCES jobs (id),
  tap INTEGER NOT NULL,
  blob BLOB NOT NULL,
  created_ms INTEGER NOT NULL,
  PRIMARY KEY (job_id, tap)
);
CREATE TABLE job_summaries (
  job_id INTEGER PRIMARY KEY REFERENCES jobs (id),
  n INTEGER NOT NULL,
  mean REAL,
  std REAL,
  mean_lo REAL,
  mean_hi REAL,
  std_lo REAL,
  std_hi REAL,
  last_phi REAL
);
)sql";

constexpr const char* kSchemaV2 = R"sql(
CREATE TABLE analysis_cache (
  key TEXT PRIMARY KEY,
  json TEXT NOT NULL,
  created_ms INTEGER NOT NULL
);
)sql";

// Version 3: each job's code version and seed, so jobs merged from run files (which carry
// their own) and jobs run here are told apart the same way.
constexpr const char* kSchemaV3 = R"sql(
ALTER TABLE jobs ADD COLUMN code_version TEXT NOT NULL DEFAULT '';
ALTER TABLE jobs ADD COLUMN seed INTEGER NOT NULL DEFAULT 1;
)sql";

// Version 4: the runs of each job (which edwards measured which taps), for job folders and
// campaigns that span code versions.
constexpr const char* kSchemaV4 = R"sql(
CREATE TABLE job_runs (
  job_id INTEGER NOT NULL REFERENCES jobs (id),
  first_tap INTEGER NOT NULL,
  code_version TEXT NOT NULL,
  started_ms INTEGER NOT NULL,
  stopped_ms INTEGER,
  PRIMARY KEY (job_id, first_tap)
) WITHOUT ROWID;
)sql";

// Version 5: the cache holds the served Analysis message (the document and its fields), not
// the document alone; a cache, so the version 4 entries are dropped.
constexpr const char* kSchemaV5 = R"sql(
DROP TABLE analysis_cache;
CREATE TABLE analysis_cache (
  key TEXT PRIMARY KEY,
  analysis BLOB NOT NULL,
  created_ms INTEGER NOT NULL
);
)sql";

// Version 6: what the server needs of each job's scene (SceneFacts), stored with the job so
// that GetAnalysis does not parse every job's scene again; filled from scene_json.
constexpr const char* kSchemaV6 = R"sql(
ALTER TABLE jobs ADD COLUMN protocol TEXT;
ALTER TABLE jobs ADD COLUMN test_area REAL;
ALTER TABLE jobs ADD COLUMN grains INTEGER;
)sql";

constexpr const char* kJobColumns =
    "j.id, j.name, j.state, j.scene_json, j.request_id, j.priority, j.labels, j.created_ms, "
    "j.started_ms, j.finished_ms, j.error_message, j.taps_total, j.taps_done, s.n, s.mean, "
    "s.std, s.mean_lo, s.mean_hi, s.std_lo, s.std_hi, s.last_phi, j.code_version, j.seed, "
    "j.protocol, j.test_area, j.grains";
constexpr const char* kJobFrom = " FROM jobs j LEFT JOIN job_summaries s ON s.job_id = j.id";

std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Jobs stored before version 3 get the seed of their scene; their code version is unknown.
void fill_seeds(sqlite::Database& db) {
  std::vector<std::pair<std::int64_t, std::uint64_t>> seeds;
  {
    sqlite::Statement s = db.prepare("SELECT id, scene_json FROM jobs");
    while (s.step())
      seeds.emplace_back(s.column_int64(0), scene_seed(nlohmann::json::parse(s.column_text(1))));
  }
  sqlite::Statement update = db.prepare("UPDATE jobs SET seed = ?2 WHERE id = ?1");
  for (const auto& [id, seed] : seeds) {
    update.bind_int64(1, id).bind_int64(2, static_cast<std::int64_t>(seed)).run();
  }
}

// Jobs stored before version 6 get the facts of their scene. A scene this parser refuses (one
// stored before it became stricter) leaves them NULL: such a job could not run here either.
void fill_scene_facts(sqlite::Database& db) {
  std::vector<std::pair<std::int64_t, SceneFacts>> facts;
  {
    sqlite::Statement s = db.prepare("SELECT id, scene_json FROM jobs");
    while (s.step()) {
      try {
        facts.emplace_back(s.column_int64(0),
                           scene_facts(parse_scene(nlohmann::json::parse(s.column_text(1)))));
      } catch (const std::exception&) {
        // left NULL
      }
    }
  }
  sqlite::Statement update =
      db.prepare("UPDATE jobs SET protocol = ?2, test_area = ?3, grains = ?4 WHERE id = ?1");
  for (const auto& [id, f] : facts) {
    update.bind_int64(1, id)
        .bind_text(2, f.protocol)
        .bind_double(3, f.test_area)
        .bind_int64(4, f.grains)
        .run();
  }
}

// Brings the schema from `version` to Store::kSchemaVersion, one step per version, each in
// the same transaction as its user_version bump.
void migrate(sqlite::Database& db, const std::string& path) {
  const std::int64_t application_id = db.pragma_int("application_id");
  const std::int64_t version = db.pragma_int("user_version");
  if (version == 0 && application_id == 0) {
    sqlite::Statement tables = db.prepare("SELECT count(*) FROM sqlite_schema");
    if (tables.step() && tables.column_int64(0) != 0) {
      throw std::runtime_error(path + " is an SQLite database, but not an edwardsd store");
    }
  } else if (application_id != Store::kApplicationId) {
    throw std::runtime_error(path + " is an SQLite database, but not an edwardsd store");
  }
  if (version > Store::kSchemaVersion) {
    throw std::runtime_error(path + " has schema version " + std::to_string(version) +
                             ", newer than this edwardsd (" +
                             std::to_string(Store::kSchemaVersion) + ")");
  }
  if (version < 1) {
    sqlite::Transaction t(db);
    db.exec("PRAGMA application_id = " + std::to_string(Store::kApplicationId) + ";" + kSchemaV1 +
            "PRAGMA user_version = 1;");
    t.commit();
  }
  if (version < 2) {
    sqlite::Transaction t(db);
    db.exec(std::string(kSchemaV2) + "PRAGMA user_version = 2;");
    t.commit();
  }
  if (version < 3) {
    sqlite::Transaction t(db);
    db.exec(kSchemaV3);
    fill_seeds(db);
    db.exec("PRAGMA user_version = 3;");
    t.commit();
  }
  if (version < 4) {
    sqlite::Transaction t(db);
    db.exec(std::string(kSchemaV4) + "PRAGMA user_version = 4;");
    t.commit();
  }
  if (version < 5) {
    sqlite::Transaction t(db);
    db.exec(std::string(kSchemaV5) + "PRAGMA user_version = 5;");
    t.commit();
  }
  if (version < 6) {
    sqlite::Transaction t(db);
    db.exec(kSchemaV6);
    fill_scene_facts(db);
    db.exec("PRAGMA user_version = 6;");
    t.commit();
  }
}

double column_or_zero(const sqlite::Statement& s, int column) {
  return s.is_null(column) ? 0.0 : s.column_double(column);
}

JobRecord read_job(const sqlite::Statement& s) {
  JobRecord j;
  j.id = s.column_int64(0);
  j.name = s.column_text(1);
  j.state = job_state_from_string(s.column_text(2)).value_or(JobState::kFailed);
  j.scene_json = s.column_text(3);
  if (!s.is_null(4)) j.request_id = s.column_text(4);
  j.priority = static_cast<std::int32_t>(s.column_int64(5));
  const nlohmann::json labels = nlohmann::json::parse(s.column_text(6), nullptr, false);
  if (labels.is_object()) {
    for (const auto& [k, v] : labels.items()) {
      if (v.is_string()) j.labels[k] = v.get<std::string>();
    }
  }
  j.created_ms = s.column_int64(7);
  j.started_ms = s.is_null(8) ? 0 : s.column_int64(8);
  j.finished_ms = s.is_null(9) ? 0 : s.column_int64(9);
  j.error_message = s.column_text(10);
  j.taps_total = static_cast<std::int32_t>(s.column_int64(11));
  j.taps_done = static_cast<std::int32_t>(s.column_int64(12));
  if (!s.is_null(13)) {
    j.summary.n = static_cast<std::int32_t>(s.column_int64(13));
    j.summary.mean = column_or_zero(s, 14);
    j.summary.std = column_or_zero(s, 15);
    j.summary.mean_lo = column_or_zero(s, 16);
    j.summary.mean_hi = column_or_zero(s, 17);
    j.summary.std_lo = column_or_zero(s, 18);
    j.summary.std_hi = column_or_zero(s, 19);
    j.summary.last_phi = column_or_zero(s, 20);
  }
  j.code_version = s.column_text(21);
  j.seed = static_cast<std::uint64_t>(s.column_int64(22));
  if (!s.is_null(23)) {
    j.facts = SceneFacts{s.column_text(23), column_or_zero(s, 24),
                         static_cast<std::int32_t>(s.column_int64(25))};
  }
  return j;
}

}  // namespace

Store::Store(const std::string& path)
    : path_(path), writer_(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) {
  sqlite3_busy_timeout(writer_.get(), kBusyTimeoutMs);
  migrate(writer_, path_);
  writer_.exec(kConnectionPragmas);
}

Store::Reader Store::reader() const {
  std::unique_lock lock(pool_mutex_);
  pool_returned_.wait(lock, [&] { return !idle_readers_.empty() || readers_open_ < kReadersMax; });
  if (!idle_readers_.empty()) {
    std::unique_ptr<sqlite::Database> db = std::move(idle_readers_.back());
    idle_readers_.pop_back();
    return Reader(*this, std::move(db));
  }
  ++readers_open_;
  lock.unlock();
  try {
    auto db = std::make_unique<sqlite::Database>(path_, SQLITE_OPEN_READONLY);
    sqlite3_busy_timeout(db->get(), kBusyTimeoutMs);
    return Reader(*this, std::move(db));
  } catch (...) {
    lock.lock();
    --readers_open_;
    pool_returned_.notify_one();
    throw;
  }
}

// Back to the pool only when idle: a read transaction left open (an exception between BEGIN and
// COMMIT) would pin an old snapshot and keep the WAL from being checkpointed.
Store::Reader::~Reader() {
  if (!db_) return;
  sqlite3* raw = db_->get();
  if (!sqlite3_get_autocommit(raw)) sqlite3_exec(raw, "ROLLBACK", nullptr, nullptr, nullptr);
  const bool idle = sqlite3_get_autocommit(raw) && sqlite3_next_stmt(raw, nullptr) == nullptr;
  std::lock_guard lock(store_->pool_mutex_);
  if (idle) {
    store_->idle_readers_.push_back(std::move(db_));
  } else {
    db_.reset();
    --store_->readers_open_;
  }
  store_->pool_returned_.notify_one();
}

int Store::readers_opened() const {
  std::lock_guard lock(pool_mutex_);
  return readers_open_;
}

void Store::changed(std::int64_t id) {
  {
    std::lock_guard lock(change_mutex_);
    ++changes_[id];
  }
  change_cv_.notify_all();
}

void Store::changed(const std::vector<std::int64_t>& ids) {
  {
    std::lock_guard lock(change_mutex_);
    for (const std::int64_t id : ids) ++changes_[id];
  }
  change_cv_.notify_all();
}

std::uint64_t Store::change_count(std::int64_t id) const {
  std::lock_guard lock(change_mutex_);
  const auto it = changes_.find(id);
  return it == changes_.end() ? 0 : it->second;
}

std::uint64_t Store::wait_for_change(std::int64_t id, std::uint64_t seen,
                                     std::chrono::milliseconds timeout) const {
  std::unique_lock lock(change_mutex_);
  const std::uint64_t wakes = wakes_;
  auto count = [&] {
    const auto it = changes_.find(id);
    return it == changes_.end() ? std::uint64_t{0} : it->second;
  };
  change_cv_.wait_for(lock, timeout, [&] { return count() != seen || wakes_ != wakes; });
  return count();
}

void Store::wake_all() {
  {
    std::lock_guard lock(change_mutex_);
    ++wakes_;
  }
  change_cv_.notify_all();
}

std::optional<std::int64_t> Store::id_of_request(const std::string& request_id) {
  if (request_id.empty()) return std::nullopt;
  sqlite::Statement s = writer_.prepare("SELECT id FROM jobs WHERE request_id = ?1");
  s.bind_text(1, request_id);
  if (!s.step()) return std::nullopt;
  return s.column_int64(0);
}

std::int64_t Store::insert_job_row(const NewJob& job, JobState state, std::int64_t created_ms) {
  nlohmann::json labels = nlohmann::json::object();
  for (const auto& [k, v] : job.labels) labels[k] = v;
  sqlite::Statement s = writer_.prepare(
      "INSERT INTO jobs (name, state, scene_json, request_id, priority, labels, created_ms, "
      "taps_total, code_version, seed, protocol, test_area, grains) VALUES (?1, ?2, ?3, ?4, ?5, "
      "?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)");
  s.bind_text(1, job.name).bind_text(2, to_string(state)).bind_text(3, job.scene_json);
  if (job.request_id.empty()) {
    s.bind_null(4);
  } else {
    s.bind_text(4, job.request_id);
  }
  s.bind_int64(5, job.priority)
      .bind_text(6, labels.dump())
      .bind_int64(7, created_ms)
      .bind_int64(8, job.taps_total)
      .bind_text(9, job.code_version)
      .bind_int64(10, static_cast<std::int64_t>(job.seed))
      .bind_text(11, job.facts.protocol)
      .bind_double(12, job.facts.test_area)
      .bind_int64(13, job.facts.grains)
      .run();
  return sqlite3_last_insert_rowid(writer_.get());
}

std::pair<JobRecord, bool> Store::insert_job(const NewJob& job) {
  std::int64_t id = 0;
  bool inserted = false;
  {
    std::lock_guard lock(write_mutex_);
    sqlite::Transaction t(writer_);
    if (const auto existing = id_of_request(job.request_id)) {
      id = *existing;
    } else {
      id = insert_job_row(job, JobState::kQueued, now_ms());
      inserted = true;
    }
    t.commit();
  }
  if (inserted) changed(id);
  return {*this->job(id), inserted};
}

std::pair<JobRecord, bool> Store::import_job(const ImportedJob& imported) {
  std::int64_t id = 0;
  bool inserted = false;
  {
    std::lock_guard lock(write_mutex_);
    sqlite::Transaction t(writer_);
    if (const auto existing = id_of_request(imported.job.request_id)) {
      id = *existing;
    } else {
      id = insert_job_row(imported.job, imported.state, imported.created_ms);
      sqlite::Statement times = writer_.prepare(
          "UPDATE jobs SET started_ms = ?2, finished_ms = ?3, error_message = ?4 WHERE id = ?1");
      times.bind_int64(1, id);
      // NULL, not 0, for a job never started: mark_running keeps a started_ms it finds.
      if (imported.started_ms != 0) {
        times.bind_int64(2, imported.started_ms);
      } else {
        times.bind_null(2);
      }
      if (imported.finished_ms != 0) {
        times.bind_int64(3, imported.finished_ms);
      } else {
        times.bind_null(3);
      }
      times.bind_text(4, imported.error_message).run();
      for (const TapRecord& tap : imported.taps) insert_tap(id, tap);
      update_summary(id);
      for (const auto& [tap, blob] : imported.checkpoints) {
        insert_checkpoint(id, tap, blob, now_ms());
      }
      sqlite::Statement run = writer_.prepare(
          "INSERT INTO job_runs (job_id, first_tap, code_version, started_ms, stopped_ms) "
          "VALUES (?1, ?2, ?3, ?4, ?5)");
      for (const JobRun& r : imported.runs) {
        run.bind_int64(1, id)
            .bind_int64(2, r.first_tap)
            .bind_text(3, r.code_version)
            .bind_int64(4, r.started_ms);
        if (r.stopped_ms != 0) {
          run.bind_int64(5, r.stopped_ms);
        } else {
          run.bind_null(5);
        }
        run.run();
      }
      inserted = true;
    }
    t.commit();
  }
  if (inserted) changed(id);
  return {*this->job(id), inserted};
}

std::optional<JobRecord> Store::job(std::int64_t id) const {
  const Reader db = reader();
  sqlite::Statement s =
      db->prepare(std::string("SELECT ") + kJobColumns + kJobFrom + " WHERE j.id = ?1");
  s.bind_int64(1, id);
  if (!s.step()) return std::nullopt;
  return read_job(s);
}

std::optional<StoredJob> Store::stored_job(std::int64_t id) const {
  const Reader db = reader();
  // One read transaction: WAL gives it one snapshot, so taps, checkpoints and runs agree even
  // while a worker commits taps meanwhile.
  db->exec("BEGIN");
  StoredJob stored;
  {
    sqlite::Statement s =
        db->prepare(std::string("SELECT ") + kJobColumns + kJobFrom + " WHERE j.id = ?1");
    s.bind_int64(1, id);
    if (!s.step()) return std::nullopt;
    stored.record = read_job(s);
  }
  {
    sqlite::Statement s = db->prepare(std::string("SELECT ") + kTapColumns +
                                      " FROM taps WHERE job_id = ?1 ORDER BY tap");
    s.bind_int64(1, id);
    while (s.step()) stored.taps.push_back(tap_from_row(s));
  }
  {
    sqlite::Statement s =
        db->prepare("SELECT tap, blob FROM checkpoints WHERE job_id = ?1 ORDER BY tap DESC");
    s.bind_int64(1, id);
    while (s.step()) {
      stored.checkpoints.emplace_back(static_cast<std::int32_t>(s.column_int64(0)),
                                      s.column_blob(1));
    }
  }
  {
    sqlite::Statement s = db->prepare(
        "SELECT first_tap, code_version, started_ms, stopped_ms FROM job_runs WHERE job_id = ?1 "
        "ORDER BY first_tap");
    s.bind_int64(1, id);
    while (s.step()) {
      JobRun r;
      r.first_tap = static_cast<std::int32_t>(s.column_int64(0));
      r.code_version = s.column_text(1);
      r.started_ms = s.column_int64(2);
      r.stopped_ms = s.is_null(3) ? 0 : s.column_int64(3);
      stored.runs.push_back(r);
    }
  }
  db->exec("COMMIT");
  return stored;
}

std::vector<JobRecord> Store::list_jobs(const JobFilter& filter, std::int64_t after_id,
                                        int limit) const {
  std::string sql = std::string("SELECT ") + kJobColumns + kJobFrom + " WHERE j.id > ?1";
  if (filter.state) sql += " AND j.state = ?2";
  // Label keys are checked at submit ([a-z0-9_-]), so the JSON path needs no escaping; the
  // key is bound as a parameter all the same.
  if (!filter.label_key.empty()) {
    sql += filter.label_value ? " AND json_extract(j.labels, '$.\"' || ?3 || '\"') = ?4"
                              : " AND json_type(j.labels, '$.\"' || ?3 || '\"') IS NOT NULL";
  }
  sql += " ORDER BY j.id LIMIT ?5";
  const Reader db = reader();
  sqlite::Statement s = db->prepare(sql);
  s.bind_int64(1, after_id);
  if (filter.state) s.bind_text(2, to_string(*filter.state));
  if (!filter.label_key.empty()) {
    s.bind_text(3, filter.label_key);
    if (filter.label_value) s.bind_text(4, *filter.label_value);
  }
  s.bind_int64(5, limit);
  std::vector<JobRecord> jobs;
  while (s.step()) jobs.push_back(read_job(s));
  return jobs;
}

std::map<JobState, std::int64_t> Store::count_by_state() const {
  const Reader db = reader();
  sqlite::Statement s = db->prepare("SELECT state, count(*) FROM jobs GROUP BY state");
  std::map<JobState, std::int64_t> counts;
  while (s.step()) {
    if (const auto state = job_state_from_string(s.column_text(0))) {
      counts[*state] = s.column_int64(1);
    }
  }
  return counts;
}

std::optional<JobRecord> Store::job_by_request_id(const std::string& request_id) const {
  const Reader db = reader();
  sqlite::Statement s =
      db->prepare(std::string("SELECT ") + kJobColumns + kJobFrom + " WHERE j.request_id = ?1");
  s.bind_text(1, request_id);
  if (!s.step()) return std::nullopt;
  return read_job(s);
}

std::vector<std::pair<std::int64_t, std::int32_t>> Store::queued_jobs() const {
  const Reader db = reader();
  sqlite::Statement s = db->prepare(
      "SELECT id, priority FROM jobs WHERE state = 'QUEUED' ORDER BY priority DESC, id");
  std::vector<std::pair<std::int64_t, std::int32_t>> jobs;
  while (s.step()) {
    jobs.emplace_back(s.column_int64(0), static_cast<std::int32_t>(s.column_int64(1)));
  }
  return jobs;
}

std::vector<std::int64_t> Store::requeue_running() {
  std::lock_guard lock(write_mutex_);
  sqlite::Transaction t(writer_);
  std::vector<std::int64_t> ids;
  {
    sqlite::Statement s = writer_.prepare("SELECT id FROM jobs WHERE state = 'RUNNING'");
    while (s.step()) ids.push_back(s.column_int64(0));
  }
  writer_.exec("UPDATE jobs SET state = 'QUEUED' WHERE state = 'RUNNING'");
  t.commit();
  changed(ids);
  return ids;
}

void Store::mark_running(std::int64_t id) {
  std::lock_guard lock(write_mutex_);
  writer_
      .prepare(
          "UPDATE jobs SET state = 'RUNNING', started_ms = coalesce(started_ms, ?2) "
          "WHERE id = ?1")
      .bind_int64(1, id)
      .bind_int64(2, now_ms())
      .run();
  changed(id);
}

void Store::mark_queued(std::int64_t id) {
  std::lock_guard lock(write_mutex_);
  sqlite::Transaction t(writer_);
  stop_current_run(id);
  writer_.prepare("UPDATE jobs SET state = 'QUEUED' WHERE id = ?1").bind_int64(1, id).run();
  t.commit();
  changed(id);
}

void Store::mark_ended(std::int64_t id, JobState state, const std::string& error_message) {
  std::lock_guard lock(write_mutex_);
  sqlite::Transaction t(writer_);
  stop_current_run(id);
  writer_.prepare("UPDATE jobs SET state = ?2, finished_ms = ?3, error_message = ?4 WHERE id = ?1")
      .bind_int64(1, id)
      .bind_text(2, to_string(state))
      .bind_int64(3, now_ms())
      .bind_text(4, error_message)
      .run();
  t.commit();
  changed(id);
}

bool Store::extend_job(std::int64_t id, const std::string& scene_json, std::int32_t taps_total) {
  std::lock_guard lock(write_mutex_);
  sqlite::Transaction t(writer_);
  writer_
      .prepare(
          "UPDATE jobs SET state = 'QUEUED', scene_json = ?2, taps_total = ?3, finished_ms = 0 "
          "WHERE id = ?1 AND state = 'SUCCEEDED'")
      .bind_int64(1, id)
      .bind_text(2, scene_json)
      .bind_int64(3, taps_total)
      .run();
  if (writer_.changes() != 1) return false;
  t.commit();
  changed(id);
  return true;
}

// Only a RUNNING job has a current run: a queued job cancelled, or one left RUNNING by a killed
// server, keeps its last run's stop unrecorded rather than wrong.
void Store::stop_current_run(std::int64_t id) {
  writer_
      .prepare(
          "UPDATE job_runs SET stopped_ms = ?2 WHERE job_id = ?1 AND stopped_ms IS NULL AND "
          "first_tap = (SELECT max(first_tap) FROM job_runs WHERE job_id = ?1) AND "
          "(SELECT state FROM jobs WHERE id = ?1) = 'RUNNING'")
      .bind_int64(1, id)
      .bind_int64(2, now_ms())
      .run();
}

void Store::start_run(std::int64_t id, std::int32_t first_tap, const std::string& code_version) {
  std::lock_guard lock(write_mutex_);
  sqlite::Transaction t(writer_);
  writer_.prepare("DELETE FROM job_runs WHERE job_id = ?1 AND first_tap >= ?2")
      .bind_int64(1, id)
      .bind_int64(2, first_tap)
      .run();
  writer_
      .prepare(
          "INSERT INTO job_runs (job_id, first_tap, code_version, started_ms) "
          "VALUES (?1, ?2, ?3, ?4)")
      .bind_int64(1, id)
      .bind_int64(2, first_tap)
      .bind_text(3, code_version)
      .bind_int64(4, now_ms())
      .run();
  t.commit();
}

void Store::update_summary(std::int64_t id) {
  std::vector<double> phi;
  {
    sqlite::Statement s = writer_.prepare("SELECT phi FROM taps WHERE job_id = ?1 ORDER BY tap");
    s.bind_int64(1, id);
    while (s.step()) phi.push_back(s.column_double(0));
  }
  JobSummary m;
  m.n = static_cast<std::int32_t>(phi.size());
  if (!phi.empty()) {
    m.mean = analysis::mean(phi);
    m.mean_lo = m.mean_hi = m.mean;
    m.last_phi = phi.back();
  }
  if (phi.size() >= 2) {
    m.std = analysis::standard_deviation(phi);
    const double n = static_cast<double>(phi.size());
    const analysis::Interval mean_ci = analysis::mean_ci95(m.mean, m.std, n);
    const analysis::Interval std_ci = analysis::std_ci95(m.std, n);
    m.mean_lo = mean_ci.lo;
    m.mean_hi = mean_ci.hi;
    m.std_lo = std_ci.lo;
    m.std_hi = std_ci.hi;
  }
  writer_
      .prepare(
          "INSERT OR REPLACE INTO job_summaries (job_id, n, mean, std, mean_lo, mean_hi, "
          "std_lo, std_hi, last_phi) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)")
      .bind_int64(1, id)
      .bind_int64(2, m.n)
      .bind_double(3, m.mean)
      .bind_double(4, m.std)
      .bind_double(5, m.mean_lo)
      .bind_double(6, m.mean_hi)
      .bind_double(7, m.std_lo)
      .bind_double(8, m.std_hi)
      .bind_double(9, m.last_phi)
      .run();
  writer_.prepare("UPDATE jobs SET taps_done = ?2 WHERE id = ?1")
      .bind_int64(1, id)
      .bind_int64(2, m.n)
      .run();
}

void Store::insert_tap(std::int64_t id, const TapRecord& tap) {
  sqlite::Statement s = writer_.prepare(std::string("INSERT INTO taps (job_id, ") + kTapColumns +
                                        ") VALUES (?1, " + tap_placeholders(2) + ")");
  s.bind_int64(1, id);
  bind_tap(s, 2, tap);
  s.run();
}

void Store::append_tap(std::int64_t id, const TapRecord& tap) {
  std::lock_guard lock(write_mutex_);
  sqlite::Transaction t(writer_);
  insert_tap(id, tap);
  update_summary(id);
  t.commit();
  changed(id);
}

void Store::insert_checkpoint(std::int64_t id, std::int32_t tap, const std::string& blob,
                              std::int64_t created_ms) {
  writer_
      .prepare(
          "INSERT OR REPLACE INTO checkpoints (job_id, tap, blob, created_ms) "
          "VALUES (?1, ?2, ?3, ?4)")
      .bind_int64(1, id)
      .bind_int64(2, tap)
      .bind_blob(3, blob)
      .bind_int64(4, created_ms)
      .run();
}

void Store::save_checkpoint(std::int64_t id, std::int32_t tap, const std::string& blob) {
  std::lock_guard lock(write_mutex_);
  sqlite::Transaction t(writer_);
  insert_checkpoint(id, tap, blob, now_ms());
  writer_
      .prepare(
          "DELETE FROM checkpoints WHERE job_id = ?1 AND tap NOT IN (SELECT tap FROM "
          "checkpoints WHERE job_id = ?1 ORDER BY tap DESC LIMIT ?2)")
      .bind_int64(1, id)
      .bind_int64(2, kCheckpointsKept)
      .run();
  t.commit();
}

std::vector<std::pair<std::int32_t, std::string>> Store::checkpoints(std::int64_t id) const {
  const Reader db = reader();
  sqlite::Statement s =
      db->prepare("SELECT tap, blob FROM checkpoints WHERE job_id = ?1 ORDER BY tap DESC");
  s.bind_int64(1, id);
  std::vector<std::pair<std::int32_t, std::string>> result;
  while (s.step()) {
    result.emplace_back(static_cast<std::int32_t>(s.column_int64(0)), s.column_blob(1));
  }
  return result;
}

void Store::truncate_taps_after(std::int64_t id, std::int32_t tap) {
  std::lock_guard lock(write_mutex_);
  sqlite::Transaction t(writer_);
  writer_.prepare("DELETE FROM taps WHERE job_id = ?1 AND tap > ?2")
      .bind_int64(1, id)
      .bind_int64(2, tap)
      .run();
  writer_.prepare("DELETE FROM checkpoints WHERE job_id = ?1 AND tap > ?2")
      .bind_int64(1, id)
      .bind_int64(2, tap)
      .run();
  update_summary(id);
  t.commit();
  changed(id);
}

std::optional<std::string> Store::cached_analysis(const std::string& key) const {
  const Reader db = reader();
  sqlite::Statement s = db->prepare("SELECT analysis FROM analysis_cache WHERE key = ?1");
  s.bind_text(1, key);
  if (!s.step()) return std::nullopt;
  return s.column_blob(0);
}

void Store::cache_analysis(const std::string& key, const std::string& analysis) {
  std::lock_guard lock(write_mutex_);
  sqlite::Transaction t(writer_);
  writer_
      .prepare(
          "INSERT OR REPLACE INTO analysis_cache (key, analysis, created_ms) VALUES (?1, ?2, ?3)")
      .bind_text(1, key)
      .bind_blob(2, analysis)
      .bind_int64(3, now_ms())
      .run();
  writer_
      .prepare(
          "DELETE FROM analysis_cache WHERE key NOT IN (SELECT key FROM analysis_cache ORDER BY "
          "created_ms DESC, rowid DESC LIMIT ?1)")
      .bind_int64(1, kAnalysesKept)
      .run();
  t.commit();
}

std::vector<TapRecord> Store::taps(std::int64_t id, std::int32_t after_tap, int limit) const {
  const Reader db = reader();
  sqlite::Statement s = db->prepare(std::string("SELECT ") + kTapColumns +
                                    " FROM taps WHERE job_id = ?1 AND tap > ?2 ORDER BY tap "
                                    "LIMIT ?3");
  s.bind_int64(1, id).bind_int64(2, after_tap).bind_int64(3, limit > 0 ? limit : -1);
  std::vector<TapRecord> taps;
  while (s.step()) taps.push_back(tap_from_row(s));
  return taps;
}

}  // namespace edwards::server
