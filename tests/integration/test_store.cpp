// The server's SQLite store and job queue, on real files.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "engine/experiment/scene.h"
#include "server/job_queue.h"
#include "server/store.h"
#include "storage/sqlite.h"
#include "tests/unit/temp_dir.h"

namespace edwards::server {
namespace {

using test_support::TempDir;

NewJob new_job(const std::string& request_id = "", std::int32_t priority = 0) {
  return NewJob{"scene",
                "{}",
                request_id,
                priority,
                {{"sweep", "a"}},
                10,
                "v",
                7,
                {"negative_g", 0.0025, 30}};
}

// The columns that version 6 added: dropped to turn a new database into an older one.
const std::string kWithoutSceneFacts =
    "ALTER TABLE jobs DROP COLUMN protocol; ALTER TABLE jobs DROP COLUMN test_area; ALTER TABLE "
    "jobs DROP COLUMN grains;";

TapRecord tap(std::int32_t n, double phi) {
  TapRecord t;
  t.tap = n;
  t.phi = phi;
  t.at_rest = true;
  t.stress = std::array<double, 4>{1, 2, 3, 4};
  t.segregation = SegregationProfile{{0.1, 0.2}, {1, 2}, {0, 3}};
  t.steps = 1000u * static_cast<std::uint64_t>(n);
  return t;
}

TEST(Store, CreatesAVersionedSchemaAndReopensIt) {
  TempDir dir;
  const std::string path = dir.file("s.sqlite");
  std::int64_t id = 0;
  {
    Store store(path);
    id = store.insert_job(new_job()).first.id;
  }
  Store again(path);
  ASSERT_TRUE(again.job(id));
  sqlite::Database db(path, SQLITE_OPEN_READONLY);
  sqlite::Statement v = db.prepare("PRAGMA user_version");
  ASSERT_TRUE(v.step());
  EXPECT_EQ(v.column_int64(0), Store::kSchemaVersion);
  sqlite::Statement j = db.prepare("PRAGMA journal_mode");
  ASSERT_TRUE(j.step());
  EXPECT_EQ(j.column_text(0), "wal");
}

TEST(Store, MigratesAVersion1Database) {
  TempDir dir;
  const std::string path = dir.file("s.sqlite");
  std::int64_t id = 0;
  {
    Store store(path);
    id = store.insert_job(new_job("kept")).first.id;
  }
  {  // What version 1 looked like: no runs, no analysis cache, no code version or seed.
    sqlite::Database db(path, SQLITE_OPEN_READWRITE);
    db.exec(kWithoutSceneFacts +
            "DROP TABLE job_runs; DROP TABLE analysis_cache; ALTER TABLE jobs DROP COLUMN "
            "code_version; "
            "ALTER TABLE jobs DROP COLUMN seed; PRAGMA user_version = 1;");
  }
  Store store(path);
  EXPECT_EQ(store.job(id)->request_id, "kept");
  EXPECT_FALSE(store.cached_analysis("k"));
  store.cache_analysis("k", "{}");
  EXPECT_EQ(store.cached_analysis("k"), "{}");
  sqlite::Database db(path, SQLITE_OPEN_READONLY);
  sqlite::Statement v = db.prepare("PRAGMA user_version");
  ASSERT_TRUE(v.step());
  EXPECT_EQ(v.column_int64(0), Store::kSchemaVersion);
}

TEST(Store, MigratesAVersion2DatabaseGivingEachJobItsSeed) {
  TempDir dir;
  const std::string path = dir.file("s.sqlite");
  std::int64_t seeded = 0;
  std::int64_t unseeded = 0;
  std::int64_t float_seeded = 0;
  {
    Store store(path);
    NewJob job = new_job();
    job.scene_json = R"({"name": "a", "seed": 18446744073709551615})";
    seeded = store.insert_job(job).first.id;
    job.scene_json = R"({"name": "b"})";
    unseeded = store.insert_job(job).first.id;
    // A scene accepts 5.0 for 5 (parse_scene); the migration reads seeds by the same rule.
    job.scene_json = R"({"name": "c", "seed": 5.0})";
    float_seeded = store.insert_job(job).first.id;
  }
  {  // What version 2 looked like: no runs, jobs without code_version and seed.
    sqlite::Database db(path, SQLITE_OPEN_READWRITE);
    db.exec(kWithoutSceneFacts +
            "DROP TABLE job_runs; ALTER TABLE jobs DROP COLUMN code_version; ALTER TABLE jobs DROP "
            "COLUMN seed; PRAGMA user_version = 2;");
  }
  Store store(path);
  EXPECT_EQ(store.job(seeded)->seed, 18446744073709551615ull);
  EXPECT_EQ(store.job(unseeded)->seed, 1u);  // the default seed
  EXPECT_EQ(store.job(float_seeded)->seed, 5u);
  EXPECT_EQ(store.job(seeded)->code_version, "");  // not recorded before version 3
  NewJob later = new_job();
  later.code_version = "0.1.0+abc";
  later.seed = 5;
  const JobRecord j = store.insert_job(later).first;
  EXPECT_EQ(j.code_version, "0.1.0+abc");
  EXPECT_EQ(j.seed, 5u);
  sqlite::Database db(path, SQLITE_OPEN_READONLY);
  sqlite::Statement v = db.prepare("PRAGMA user_version");
  ASSERT_TRUE(v.step());
  EXPECT_EQ(v.column_int64(0), Store::kSchemaVersion);
}

// Version 5 caches the served Analysis message (bytes, NULs included); the JSON documents of
// version 4 are dropped with their table.
TEST(Store, AVersion4DatabaseGetsTheMessageCache) {
  TempDir dir;
  const std::string path = dir.file("s.sqlite");
  { Store store(path); }
  {  // What version 4 looked like: analysis documents as JSON text.
    sqlite::Database db(path, SQLITE_OPEN_READWRITE);
    db.exec(
        kWithoutSceneFacts +
        "DROP TABLE analysis_cache; CREATE TABLE analysis_cache (key TEXT PRIMARY KEY, json TEXT "
        "NOT NULL, created_ms INTEGER NOT NULL); INSERT INTO analysis_cache VALUES ('k', '{}', "
        "1); PRAGMA user_version = 4;");
  }
  Store store(path);
  EXPECT_FALSE(store.cached_analysis("k"));
  const std::string bytes("\x0a\x00\x01\xff", 4);
  store.cache_analysis("k", bytes);
  EXPECT_EQ(store.cached_analysis("k"), bytes);
}

std::string scene_file(const std::string& name) {
  std::ifstream in(std::string(EDWARDS_SOURCE_DIR "/scenes/small/") + name);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(Store, AJobKeepsTheFactsOfItsScene) {
  TempDir dir;
  Store store(dir.file("s.sqlite"));
  NewJob job = new_job();
  job.facts = {"rotating_g", 0.016384, 1184};
  const JobRecord stored = store.insert_job(job).first;
  ASSERT_TRUE(stored.facts);
  EXPECT_EQ(stored.facts->protocol, "rotating_g");
  EXPECT_EQ(stored.facts->test_area, 0.016384);
  EXPECT_EQ(stored.facts->grains, 1184);
}

// Version 6 stores each job's SceneFacts; the migration takes them from scene_json, by the
// same scene_facts as submit, and leaves them unknown for a scene this parser refuses.
TEST(Store, AVersion5DatabaseGetsEachJobsSceneFacts) {
  TempDir dir;
  const std::string path = dir.file("s.sqlite");
  std::int64_t negative = 0, rotating = 0, unreadable = 0;
  {
    Store store(path);
    NewJob job = new_job();
    job.scene_json = scene_file("negative-g.json");
    negative = store.insert_job(job).first.id;
    job.scene_json = scene_file("rotating-g.json");
    rotating = store.insert_job(job).first.id;
    job.scene_json = R"({"name": "older", "grains": "many"})";
    unreadable = store.insert_job(job).first.id;
  }
  {  // What version 5 looked like: no scene facts.
    sqlite::Database db(path, SQLITE_OPEN_READWRITE);
    db.exec(kWithoutSceneFacts + "PRAGMA user_version = 5;");
  }
  Store store(path);
  for (const auto& [id, file] :
       {std::pair{negative, "negative-g.json"}, std::pair{rotating, "rotating-g.json"}}) {
    const SceneFacts want = scene_facts(parse_scene(nlohmann::json::parse(scene_file(file))));
    const std::optional<JobRecord> job = store.job(id);
    ASSERT_TRUE(job && job->facts) << file;
    EXPECT_EQ(job->facts->protocol, want.protocol);
    EXPECT_EQ(job->facts->test_area, want.test_area);
    EXPECT_EQ(job->facts->grains, want.grains);
  }
  EXPECT_EQ(store.job(negative)->facts->protocol, "negative_g");
  EXPECT_EQ(store.job(rotating)->facts->protocol, "rotating_g");
  EXPECT_GT(store.job(negative)->facts->grains, 0);
  EXPECT_FALSE(store.job(unreadable)->facts);
  sqlite::Database db(path, SQLITE_OPEN_READONLY);
  sqlite::Statement v = db.prepare("PRAGMA user_version");
  ASSERT_TRUE(v.step());
  EXPECT_EQ(v.column_int64(0), Store::kSchemaVersion);
}

TEST(Store, RefusesAForeignOrNewerDatabase) {
  TempDir dir;
  {
    sqlite::Database db(dir.file("other.sqlite"), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    db.exec("CREATE TABLE t (x)");
  }
  EXPECT_THROW(Store(dir.file("other.sqlite")), std::runtime_error);
  { Store store(dir.file("new.sqlite")); }
  {
    sqlite::Database db(dir.file("new.sqlite"), SQLITE_OPEN_READWRITE);
    db.exec("PRAGMA user_version = 99");
  }
  EXPECT_THROW(Store(dir.file("new.sqlite")), std::runtime_error);
}

TEST(Store, ARequestIdMakesOneJob) {
  TempDir dir;
  Store store(dir.file("s.sqlite"));
  const auto [a, a_new] = store.insert_job(new_job("r1"));
  const auto [b, b_new] = store.insert_job(new_job("r1"));
  const auto [c, c_new] = store.insert_job(new_job());
  const auto [d, d_new] = store.insert_job(new_job());
  EXPECT_TRUE(a_new);
  EXPECT_FALSE(b_new);
  EXPECT_EQ(a.id, b.id);
  EXPECT_TRUE(c_new && d_new);  // no request_id: never deduplicated
  EXPECT_NE(c.id, d.id);
  EXPECT_EQ(store.job_by_request_id("r1")->id, a.id);
  EXPECT_EQ(a.labels.at("sweep"), "a");
  EXPECT_EQ(a.state, JobState::kQueued);
}

TEST(Store, TapsKeepTheSummaryUpToDateAndTruncationRecomputesIt) {
  TempDir dir;
  Store store(dir.file("s.sqlite"));
  const std::int64_t id = store.insert_job(new_job()).first.id;
  store.append_tap(id, tap(1, 0.80));
  EXPECT_EQ(store.job(id)->summary.n, 1);
  EXPECT_EQ(store.job(id)->summary.mean, 0.80);
  store.append_tap(id, tap(2, 0.82));
  store.append_tap(id, tap(3, 0.84));
  JobRecord j = *store.job(id);
  EXPECT_EQ(j.taps_done, 3);
  EXPECT_NEAR(j.summary.mean, 0.82, 1e-15);
  EXPECT_NEAR(j.summary.std, 0.02, 1e-15);
  EXPECT_LT(j.summary.mean_lo, 0.82);
  EXPECT_GT(j.summary.mean_hi, 0.82);
  EXPECT_LT(j.summary.std_lo, 0.02);
  EXPECT_GT(j.summary.std_hi, 0.02);
  EXPECT_EQ(j.summary.last_phi, 0.84);
  EXPECT_THROW(store.append_tap(id, tap(3, 0.9)), sqlite::Error);  // never doubled

  const std::vector<TapRecord> taps = store.taps(id, 0, 0);
  ASSERT_EQ(taps.size(), 3u);
  EXPECT_EQ(taps[1].phi, 0.82);
  EXPECT_EQ(taps[1].stress->at(2), 3.0);
  EXPECT_EQ(taps[1].segregation->large_below, (std::vector<std::int32_t>{0, 3}));
  EXPECT_EQ(taps[1].steps, 2000u);
  EXPECT_EQ(store.taps(id, 1, 1).at(0).tap, 2);

  store.save_checkpoint(id, 1, "one");
  store.save_checkpoint(id, 2, "two");
  store.save_checkpoint(id, 3, "three");
  const auto checkpoints = store.checkpoints(id);
  ASSERT_EQ(checkpoints.size(), 2u);  // the newest two
  EXPECT_EQ(checkpoints[0].first, 3);
  EXPECT_EQ(checkpoints[1].second, "two");

  store.truncate_taps_after(id, 2);
  j = *store.job(id);
  EXPECT_EQ(j.taps_done, 2);
  EXPECT_NEAR(j.summary.mean, 0.81, 1e-15);
  EXPECT_EQ(store.checkpoints(id).size(), 1u);
}

TEST(Store, RunningJobsAreRequeuedAndStatesFilter) {
  TempDir dir;
  Store store(dir.file("s.sqlite"));
  const std::int64_t a = store.insert_job(new_job("", 0)).first.id;
  const std::int64_t b = store.insert_job(new_job("", 5)).first.id;
  const std::int64_t c = store.insert_job(new_job("", 0)).first.id;
  store.mark_running(a);
  store.mark_ended(c, JobState::kFailed, "boom");
  EXPECT_EQ(store.job(c)->error_message, "boom");
  EXPECT_EQ(store.requeue_running(), (std::vector<std::int64_t>{a}));
  EXPECT_NE(store.job(a)->started_ms, 0);
  const auto queued = store.queued_jobs();
  ASSERT_EQ(queued.size(), 2u);
  EXPECT_EQ(queued[0].first, b);  // higher priority first
  EXPECT_EQ(queued[1].first, a);
  JobFilter failed;
  failed.state = JobState::kFailed;
  EXPECT_EQ(store.list_jobs(failed, 0, 10).size(), 1u);
  JobFilter label;
  label.label_key = "sweep";
  label.label_value = "b";
  EXPECT_TRUE(store.list_jobs(label, 0, 10).empty());
  EXPECT_EQ(store.list_jobs({}, a, 10).size(), 2u);
}

TEST(StoreRuns, RecordWhichCodeVersionMeasuredWhichTaps) {
  TempDir dir;
  Store store(dir.file("s.sqlite"));
  const std::int64_t id = store.insert_job(NewJob{"s", "{}", "", 0, {}, 10, "v1", 1, {}}).first.id;
  store.start_run(id, 1, "v1");
  store.mark_running(id);
  store.mark_queued(id);  // stopped: the run's end is recorded
  store.start_run(id, 5, "v2");
  store.mark_running(id);
  store.start_run(id, 3, "v3");  // resumed from an earlier checkpoint: v2's taps are gone
  store.mark_running(id);
  store.mark_ended(id, JobState::kSucceeded);
  const std::vector<JobRun> runs = store.stored_job(id)->runs;
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].first_tap, 1);
  EXPECT_EQ(runs[0].code_version, "v1");
  EXPECT_GE(runs[0].stopped_ms, runs[0].started_ms);
  EXPECT_GT(runs[0].started_ms, 0);
  EXPECT_EQ(runs[1].first_tap, 3);
  EXPECT_EQ(runs[1].code_version, "v3");
  EXPECT_NE(runs[1].stopped_ms, 0);

  // A queued job cancelled, or one left RUNNING by a killed server, has no current run: its
  // last run's end stays unrecorded rather than wrong.
  const std::int64_t other =
      store.insert_job(NewJob{"s", "{}", "", 0, {}, 10, "v1", 1, {}}).first.id;
  store.start_run(other, 1, "v1");
  store.mark_running(other);
  store.requeue_running();
  store.mark_ended(other, JobState::kCancelled);
  EXPECT_EQ(store.stored_job(other)->runs.at(0).stopped_ms, 0);
}

TEST(StoreRuns, AVersion3DatabaseGetsTheRunsTable) {
  TempDir dir;
  const std::string path = dir.file("s.sqlite");
  std::int64_t id = 0;
  {
    Store store(path);
    id = store.insert_job(NewJob{"s", "{}", "kept", 0, {}, 10, "v1", 1, {}}).first.id;
  }
  {
    sqlite::Database db(path, SQLITE_OPEN_READWRITE);
    db.exec(kWithoutSceneFacts + "DROP TABLE job_runs; PRAGMA user_version = 3;");
  }
  Store store(path);
  EXPECT_EQ(store.job(id)->request_id, "kept");
  EXPECT_TRUE(store.stored_job(id)->runs.empty());
  store.start_run(id, 1, "v2");
  EXPECT_EQ(store.stored_job(id)->runs.at(0).code_version, "v2");
}

// Many readers at once while the writer commits taps: the pool stays bounded, and each read
// sees a whole commit (taps_done equals the taps read in the same snapshot never goes back).
TEST(StoreReaders, ABoundedPoolServesConcurrentReadsWhileTheWriterCommits) {
  TempDir dir;
  Store store(dir.file("s.sqlite"));
  const std::int64_t id = store.insert_job(new_job()).first.id;
  constexpr int kTaps = 300;
  std::atomic<bool> done{false};
  std::atomic<int> faults{0};
  std::vector<std::thread> readers;
  for (int r = 0; r < 16; ++r) {
    readers.emplace_back([&] {
      std::int32_t last = 0;
      while (!done.load()) {
        const std::optional<StoredJob> s = store.stored_job(id);
        const std::int32_t n = static_cast<std::int32_t>(s->taps.size());
        if (s->record.taps_done != n || n < last) ++faults;
        for (std::int32_t i = 0; i < n; ++i) {
          if (s->taps[static_cast<std::size_t>(i)].tap != i + 1) ++faults;
        }
        last = n;
        if (static_cast<std::int32_t>(store.taps(id, 0, 0).size()) < n) ++faults;
      }
    });
  }
  for (std::int32_t n = 1; n <= kTaps; ++n) store.append_tap(id, tap(n, 0.8));
  done.store(true);
  for (std::thread& t : readers) t.join();
  EXPECT_EQ(faults.load(), 0);
  EXPECT_GE(store.readers_opened(), 1);
  EXPECT_LE(store.readers_opened(), Store::kReadersMax);
  EXPECT_EQ(store.job(id)->taps_done, kTaps);
}

// A read transaction left open by an error is rolled back before its connection is reused, so
// the next read through it sees new commits.
TEST(StoreReaders, AReusedConnectionSeesNewCommits) {
  TempDir dir;
  Store store(dir.file("s.sqlite"));
  const std::int64_t id = store.insert_job(new_job()).first.id;
  EXPECT_FALSE(store.stored_job(id + 1));  // returns inside its read transaction
  for (std::int32_t n = 1; n <= 3; ++n) {
    store.append_tap(id, tap(n, 0.8));
    EXPECT_EQ(store.job(id)->taps_done, n);
    EXPECT_EQ(store.stored_job(id)->taps.size(), static_cast<std::size_t>(n));
  }
  EXPECT_EQ(store.readers_opened(), 1);
}

// wait_for_change wakes on a commit of that job, not of another, and on wake_all.
TEST(StoreChanges, WaitersWakeOnTheirJobsCommits) {
  TempDir dir;
  Store store(dir.file("s.sqlite"));
  const std::int64_t a = store.insert_job(new_job()).first.id;
  const std::int64_t b = store.insert_job(new_job()).first.id;
  const std::uint64_t seen = store.change_count(a);
  std::atomic<std::uint64_t> woke_with{seen};
  const auto start = std::chrono::steady_clock::now();
  std::thread waiter([&] { woke_with = store.wait_for_change(a, seen, std::chrono::seconds(20)); });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  store.append_tap(b, tap(1, 0.8));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(woke_with.load(), seen);  // still waiting: b is not a
  store.append_tap(a, tap(1, 0.8));
  waiter.join();
  EXPECT_GT(woke_with.load(), seen);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));

  const std::uint64_t now = store.change_count(a);
  std::thread stopped([&] { woke_with = store.wait_for_change(a, now, std::chrono::seconds(20)); });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  store.wake_all();
  stopped.join();
  EXPECT_EQ(woke_with.load(), now);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
}

TEST(JobQueue, TakesByPriorityThenAge) {
  JobQueue q(3);
  EXPECT_TRUE(q.push(1, 0));
  EXPECT_TRUE(q.push(2, 5));
  EXPECT_TRUE(q.push(3, 0));
  EXPECT_FALSE(q.push(4, 9));  // full
  EXPECT_TRUE(q.full());
  q.push_unbounded(5, 5);
  EXPECT_TRUE(q.remove(3));
  EXPECT_FALSE(q.remove(3));
  EXPECT_EQ(q.pop(), 2);
  EXPECT_EQ(q.pop(), 5);
  EXPECT_EQ(q.pop(), 1);
  std::thread closer([&q] { q.close(); });
  EXPECT_EQ(q.pop(), std::nullopt);  // woken by close()
  closer.join();
}

}  // namespace
}  // namespace edwards::server
