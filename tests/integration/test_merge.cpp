// edwards merge's core: run files imported into the server's store, once, whole or not at all.
#include <gtest/gtest.h>

#include <bit>
#include <fstream>

#include "server/merge.h"
#include "server/store.h"
#include "server_process.h"
#include "storage/run_file.h"
#include "tests/unit/temp_dir.h"

namespace edwards::server {
namespace {

using test_support::TempDir;

constexpr int kTaps = 3;

TapRecord a_tap(std::int32_t k) {
  TapRecord t;
  t.tap = k;
  t.phi = 0.8 + 1.0 / (3.0 * k);
  t.phi_left = std::nextafter(t.phi, 0.0);
  t.phi_right = 1e-310;  // subnormal
  t.kinetic_energy = 1.0 / 7.0 * 1e-12;
  t.at_rest = k % 2 == 1;
  t.stress = std::array<double, 4>{1.0 / 3.0, 2, 3, 4};
  t.time = 3.0 * k + 1.0 / 3.0;
  t.steps = 60000ull * static_cast<std::uint64_t>(k);
  t.relaxation_time = 2.9 - 1.0 / 11.0;
  return t;
}

// A run file as `edwards task` leaves it: `taps` taps, then the status.
std::string run_file(const TempDir& dir, const std::string& name, int taps, RunStatus status,
                     const std::string& message = "") {
  const std::string path = dir.file(name);
  const nlohmann::json scene = nlohmann::json::parse(test_support::small_scene(kTaps, 1));
  RunFile run = RunFile::create(path, scene, 11, "0.1.0+test");
  for (int k = 1; k <= taps; ++k) run.on_tap(a_tap(k));
  run.on_checkpoint(taps, "blob");
  if (status != RunStatus::kRunning) run.set_status(status, message);
  return path;
}

std::int64_t job_count(const Store& store) { return store.list_jobs({}, 0, 1000).size(); }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Merge, AFinishedRunBecomesASucceededJobWithItsTapsBitForBit) {
  TempDir dir;
  Store store(dir.file("server.sqlite"));
  const std::string path = run_file(dir, "task-4.sqlite", kTaps, RunStatus::kFinished);
  const MergeResult r = merge_run_file(store, path, {{"sweep", "s1"}});
  ASSERT_TRUE(r.imported);
  const JobRecord& j = r.job;
  EXPECT_EQ(j.state, JobState::kSucceeded);
  EXPECT_EQ(j.name, "server-test");
  EXPECT_EQ(j.code_version, "0.1.0+test");
  EXPECT_EQ(j.seed, 11u);
  EXPECT_EQ(j.taps_total, kTaps);
  EXPECT_EQ(j.taps_done, kTaps);
  EXPECT_EQ(j.labels.at("source"), "merge");
  EXPECT_EQ(j.labels.at("sweep_index"), "4");  // from the name task-4.sqlite
  EXPECT_EQ(j.labels.at("sweep"), "s1");
  EXPECT_EQ(nlohmann::json::parse(j.scene_json), RunFile::open(path).scene());
  EXPECT_EQ(j.request_id.rfind("merge-", 0), 0u);
  EXPECT_GT(j.created_ms, 1'600'000'000'000);
  EXPECT_GE(j.finished_ms, j.created_ms);
  EXPECT_EQ(j.summary.n, kTaps);
  EXPECT_EQ(j.summary.last_phi, a_tap(kTaps).phi);

  const std::vector<TapRecord> taps = store.taps(j.id, 0, 0);
  ASSERT_EQ(taps.size(), static_cast<std::size_t>(kTaps));
  for (int k = 0; k < kTaps; ++k) {
    const TapRecord want = a_tap(k + 1);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(taps[k].phi), std::bit_cast<std::uint64_t>(want.phi));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(taps[k].phi_right),
              std::bit_cast<std::uint64_t>(want.phi_right));
    EXPECT_EQ(taps[k].stress->at(0), want.stress->at(0));
    EXPECT_EQ(taps[k].steps, want.steps);
    EXPECT_EQ(taps[k].at_rest, want.at_rest);
  }
}

TEST(Merge, TheSameFileOrACopyOfItIsImportedOnce) {
  TempDir dir;
  Store store(dir.file("server.sqlite"));
  const std::string path = run_file(dir, "run.sqlite", kTaps, RunStatus::kFinished);
  const MergeResult first = merge_run_file(store, path);
  std::filesystem::copy_file(path, dir.file("copy.sqlite"));
  const MergeResult again = merge_run_file(store, path);
  const MergeResult copy = merge_run_file(store, dir.file("copy.sqlite"));
  EXPECT_TRUE(first.imported);
  EXPECT_FALSE(again.imported);
  EXPECT_FALSE(copy.imported);
  EXPECT_EQ(again.job.id, first.job.id);
  EXPECT_EQ(copy.job.id, first.job.id);
  EXPECT_EQ(job_count(store), 1);
  EXPECT_EQ(first.job.labels.count("sweep_index"), 0u);  // not a task-I.sqlite
  // Another run of the same scene is another job.
  EXPECT_TRUE(
      merge_run_file(store, run_file(dir, "other.sqlite", kTaps, RunStatus::kFinished)).imported);
  EXPECT_EQ(job_count(store), 2);
}

TEST(Merge, AFailedRunIsAFailedJobWithItsMessageAndTaps) {
  TempDir dir;
  Store store(dir.file("server.sqlite"));
  const MergeResult r = merge_run_file(
      store, run_file(dir, "task-0.sqlite", 2, RunStatus::kFailed, "grain 3 left the box"));
  EXPECT_EQ(r.job.state, JobState::kFailed);
  EXPECT_EQ(r.job.error_message, "grain 3 left the box");
  EXPECT_EQ(r.job.taps_done, 2);
}

TEST(Merge, RefusesUnfinishedForeignAndDamagedFilesNamingThemAndChangingNothing) {
  TempDir dir;
  Store store(dir.file("server.sqlite"));
  const std::string running = run_file(dir, "task-1.sqlite", 2, RunStatus::kRunning);
  std::string e = error_of([&] { merge_run_file(store, running); });
  EXPECT_NE(e.find(running), std::string::npos) << e;
  EXPECT_NE(e.find("unfinished"), std::string::npos) << e;

  std::ofstream(dir.file("scene.json")) << test_support::small_scene(kTaps, 1);
  e = error_of([&] { merge_run_file(store, dir.file("scene.json")); });
  EXPECT_NE(e.find(dir.file("scene.json")), std::string::npos) << e;
  e = error_of([&] { merge_run_file(store, dir.file("server.sqlite")); });  // the store itself
  EXPECT_NE(e.find("not an edwards run file"), std::string::npos) << e;

  // "finished" with fewer taps than its scene asks for.
  const std::string short_run = run_file(dir, "short.sqlite", 2, RunStatus::kFinished);
  e = error_of([&] { merge_run_file(store, short_run); });
  EXPECT_NE(e.find("2 of its 3 taps"), std::string::npos) << e;
  EXPECT_EQ(job_count(store), 0);
}

TEST(Merge, AFailureInsideTheImportLeavesNoTrace) {
  TempDir dir;
  const std::string db = dir.file("server.sqlite");
  Store store(db);
  {  // The second tap's insert fails, after the job row and the first tap went in.
    sqlite::Database raw(db, SQLITE_OPEN_READWRITE);
    raw.exec(
        "CREATE TRIGGER fail_tap BEFORE INSERT ON taps WHEN NEW.tap = 2 "
        "BEGIN SELECT RAISE(ABORT, 'injected failure'); END;");
  }
  const std::string path = run_file(dir, "task-2.sqlite", kTaps, RunStatus::kFinished);
  const std::string e = error_of([&] { merge_run_file(store, path); });
  EXPECT_NE(e.find("injected failure"), std::string::npos) << e;
  EXPECT_NE(e.find(path), std::string::npos) << e;
  EXPECT_EQ(job_count(store), 0);
  sqlite::Database raw(db, SQLITE_OPEN_READWRITE);
  sqlite::Statement taps = raw.prepare("SELECT count(*) FROM taps");
  ASSERT_TRUE(taps.step());
  EXPECT_EQ(taps.column_int64(0), 0);
  raw.exec("DROP TRIGGER fail_tap");
  EXPECT_TRUE(merge_run_file(store, path).imported);  // and the retry imports it
}

}  // namespace
}  // namespace edwards::server
