#include "storage/run_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "engine/experiment/run.h"
#include "storage/segregation_json.h"
#include "storage/tap_row.h"

namespace edwards {
namespace {

// Journal and durability. WAL: a reader (the server, an analysis) never blocks the writer and a
// killed writer leaves a consistent file. synchronous=FULL: every commit (one per tap, which
// costs seconds to minutes of simulation) is fsync'ed, so even a power loss loses at most the
// tap in flight; NORMAL would only protect against a killed process, and the fsync is cheap at
// this rate.
constexpr const char* kConnectionPragmas =
    "PRAGMA journal_mode = WAL;"
    "PRAGMA synchronous = FULL;";
constexpr int kBusyTimeoutMs = 10000;

const std::string kSchema = std::string(R"sql(
CREATE TABLE run (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  scene TEXT NOT NULL,             -- the scene JSON as given
  seed INTEGER NOT NULL,           -- uint64 stored as its int64 bit pattern
  code_version TEXT NOT NULL,
  created_at TEXT NOT NULL,        -- ISO 8601, UTC
  status TEXT NOT NULL CHECK (status IN ('running', 'finished', 'failed')),
  message TEXT NOT NULL DEFAULT ''
);
CREATE TABLE taps (
  tap INTEGER PRIMARY KEY,         -- from 1)sql") +
                            kTapValueColumnsSql + R"sql(
);
CREATE TABLE checkpoints (
  tap INTEGER PRIMARY KEY,         -- the state after this tap
  blob BLOB NOT NULL,
  created_at TEXT NOT NULL
);
)sql";

constexpr const char* kNow = "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')";

void configure(sqlite::Database& db) {
  sqlite3_busy_timeout(db.get(), kBusyTimeoutMs);
  db.exec(kConnectionPragmas);
}

void remove_run_files(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix, ec);
}

RunStatus status_from_text(const std::string& text, const std::string& path) {
  for (RunStatus s : {RunStatus::kRunning, RunStatus::kFinished, RunStatus::kFailed}) {
    if (text == to_string(s)) return s;
  }
  throw std::runtime_error("run file " + path + " has an unknown status '" + text + "'");
}

}  // namespace

std::string_view to_string(RunStatus status) {
  switch (status) {
    case RunStatus::kRunning:
      return "running";
    case RunStatus::kFinished:
      return "finished";
    case RunStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

RunFile::RunFile(sqlite::Database db) : db_(std::move(db)) {
  insert_tap_ = db_.prepare(std::string("INSERT INTO taps (") + kTapColumns + ") VALUES (" +
                            tap_placeholders(1) + ")");
}

RunFile RunFile::create(const std::string& path, const nlohmann::json& scene_source,
                        std::uint64_t seed, std::string code_version) {
  // O_EXCL: refusing an existing file and creating ours is one atomic step, so two runs given
  // the same --out cannot both write into it.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (errno == EEXIST) {
      throw std::runtime_error("run file " + path +
                               " already exists: not overwriting it (give another --out, or "
                               "continue it with --resume)");
    }
    throw std::runtime_error("cannot create run file " + path + ": " + std::strerror(errno));
  }
  ::close(fd);
  try {
    // An empty file is an empty SQLite database.
    sqlite::Database db(path, SQLITE_OPEN_READWRITE);
    configure(db);
    {
      sqlite::Transaction t(db);
      db.exec("PRAGMA application_id = " + std::to_string(kApplicationId) + ";" +
              "PRAGMA user_version = " + std::to_string(kSchemaVersion) + ";" + kSchema);
      sqlite::Statement insert =
          db.prepare(std::string("INSERT INTO run (id, scene, seed, code_version, created_at, "
                                 "status) VALUES (1, ?1, ?2, ?3, ") +
                     kNow + ", 'running')");
      insert.bind_text(1, scene_source.dump())
          .bind_int64(2, static_cast<std::int64_t>(seed))
          .bind_text(3, code_version)
          .run();
      t.commit();
    }
    return RunFile(std::move(db));
  } catch (...) {
    remove_run_files(path);  // ours: created above
    throw;
  }
}

RunFile RunFile::open(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::runtime_error("run file " + path + " does not exist or is not a file");
  }
  sqlite::Database db(path, SQLITE_OPEN_READWRITE);
  sqlite3_busy_timeout(db.get(), kBusyTimeoutMs);
  // Identify the file before changing anything in it: a foreign database is left untouched.
  std::int64_t application_id = 0;
  std::int64_t version = 0;
  try {
    application_id = db.pragma_int("application_id");
    version = db.pragma_int("user_version");
  } catch (const sqlite::Error& e) {
    throw std::runtime_error("cannot open run file " + path + ": " +
                             (e.code() == SQLITE_NOTADB ? "not an SQLite database" : e.what()));
  }
  if (application_id != kApplicationId) {
    throw std::runtime_error("cannot open run file " + path +
                             ": an SQLite database, but not an edwards run file");
  }
  if (version != kSchemaVersion) {
    throw std::runtime_error("cannot open run file " + path + ": schema version " +
                             std::to_string(version) + ", this edwards reads version " +
                             std::to_string(kSchemaVersion) +
                             (version > kSchemaVersion ? " (written by a newer edwards)" : ""));
  }
  configure(db);
  {
    sqlite::Statement s = db.prepare("SELECT count(*) FROM run");
    if (!s.step() || s.column_int64(0) != 1) {
      throw std::runtime_error("run file " + path + " is damaged: no run row");
    }
  }
  return RunFile(std::move(db));
}

bool RunFile::is_unborn(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  if (std::filesystem::file_size(path, ec) == 0 && !ec) return true;
  try {
    sqlite::Database db(path, SQLITE_OPEN_READONLY);
    sqlite::Statement tables = db.prepare("SELECT count(*) FROM sqlite_schema");
    return tables.step() && tables.column_int64(0) == 0 && db.pragma_int("application_id") == 0;
  } catch (const sqlite::Error&) {
    return false;  // not SQLite, or unreadable: not ours to replace
  }
}

void RunFile::remove(const std::string& path) { remove_run_files(path); }

nlohmann::json RunFile::scene() const {
  sqlite::Statement s = query("SELECT scene FROM run WHERE id = 1");
  s.step();
  try {
    return nlohmann::json::parse(s.column_text(0));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("run file " + path() + " holds an unreadable scene: " + e.what());
  }
}

std::uint64_t RunFile::seed() const {
  sqlite::Statement s = query("SELECT seed FROM run WHERE id = 1");
  s.step();
  return static_cast<std::uint64_t>(s.column_int64(0));
}

std::string RunFile::code_version() const {
  sqlite::Statement s = query("SELECT code_version FROM run WHERE id = 1");
  s.step();
  return s.column_text(0);
}

std::string RunFile::created_at() const {
  sqlite::Statement s = query("SELECT created_at FROM run WHERE id = 1");
  s.step();
  return s.column_text(0);
}

RunFile::Status RunFile::status() const {
  sqlite::Statement s = query("SELECT status, message FROM run WHERE id = 1");
  s.step();
  return {status_from_text(s.column_text(0), path()), s.column_text(1)};
}

void RunFile::extend_to(std::int32_t taps) {
  const nlohmann::json extended = scene_with_more_taps(scene(), taps);
  db_.prepare("UPDATE run SET scene = ?1 WHERE id = 1").bind_text(1, extended.dump()).run();
}

void RunFile::set_status(RunStatus status, const std::string& message) {
  sqlite::Statement s = db_.prepare("UPDATE run SET status = ?1, message = ?2 WHERE id = 1");
  s.bind_text(1, to_string(status)).bind_text(2, message).run();
}

std::vector<TapRecord> RunFile::taps() const {
  sqlite::Statement s = query(std::string("SELECT ") + kTapColumns + " FROM taps ORDER BY tap");
  std::vector<TapRecord> taps;
  while (s.step()) {
    try {
      taps.push_back(tap_from_row(s));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error("run file " + path() + ": unreadable segregation of tap " +
                               std::to_string(s.column_int64(0)) + ": " + e.what());
    }
  }
  return taps;
}

std::vector<StoredCheckpoint> RunFile::checkpoints() const {
  sqlite::Statement s = query("SELECT tap, blob FROM checkpoints ORDER BY tap DESC");
  std::vector<StoredCheckpoint> result;
  while (s.step()) {
    result.push_back(
        StoredCheckpoint{static_cast<std::int32_t>(s.column_int64(0)), s.column_blob(1)});
  }
  return result;
}

std::int32_t RunFile::taps_stored() const {
  sqlite::Statement s = query("SELECT COUNT(*) FROM taps");
  s.step();
  return static_cast<std::int32_t>(s.column_int64(0));
}

std::optional<std::string> RunFile::last_checkpoint_at() const {
  sqlite::Statement s = query("SELECT created_at FROM checkpoints ORDER BY tap DESC LIMIT 1");
  if (!s.step()) return std::nullopt;
  return s.column_text(0);
}

void RunFile::truncate_taps_after(std::int32_t tap) {
  sqlite::Transaction t(db_);
  db_.prepare("DELETE FROM taps WHERE tap > ?1").bind_int64(1, tap).run();
  db_.prepare("DELETE FROM checkpoints WHERE tap > ?1").bind_int64(1, tap).run();
  t.commit();
}

void RunFile::on_tap(const TapRecord& tap) {
  sqlite::Statement& s = insert_tap_;
  bind_tap(s, 1, tap);
  // Outside an explicit transaction the INSERT is its own transaction: committed on return.
  try {
    s.run();
  } catch (const sqlite::Error& e) {
    s.reset();
    if (e.code() == SQLITE_CONSTRAINT_PRIMARYKEY) {
      throw std::runtime_error("tap " + std::to_string(tap.tap) + " is already stored in " +
                               path());
    }
    throw;
  }
}

void RunFile::on_checkpoint(std::int32_t tap, const std::string& blob) {
  sqlite::Transaction t(db_);
  db_.prepare(std::string("INSERT OR REPLACE INTO checkpoints (tap, blob, created_at) VALUES "
                          "(?1, ?2, ") +
              kNow + ")")
      .bind_int64(1, tap)
      .bind_blob(2, blob)
      .run();
  db_.prepare(
         "DELETE FROM checkpoints WHERE tap NOT IN "
         "(SELECT tap FROM checkpoints ORDER BY tap DESC LIMIT ?1)")
      .bind_int64(1, kCheckpointsKept)
      .run();
  t.commit();
}

}  // namespace edwards
