// kill -9 inside an SQLite commit: edwardsd runs with an LD_PRELOAD shim (shim/) that SIGKILLs
// it inside the N-th fsync of its WAL, i.e. while a tap or a checkpoint is being committed.
// After each crash the database is intact and its taps run 1..n without a gap or a double;
// after the last, a normal server finishes the job with the series of an uninterrupted run.
#include <gtest/gtest.h>

#include <csignal>
#include <string>
#include <vector>

#include "server_process.h"
#include "storage/sqlite.h"
#include "tests/unit/temp_dir.h"

namespace edwards {
namespace {

using test_support::ServerProcess;
using test_support::TempDir;

// The stored tap numbers of job 1, in order, after an integrity check of the whole file.
std::vector<std::int64_t> stored_tap_numbers(const std::string& db_path) {
  sqlite::Database db(db_path, SQLITE_OPEN_READWRITE);  // read-write: recovers the WAL
  sqlite::Statement check = db.prepare("PRAGMA integrity_check");
  EXPECT_TRUE(check.step());
  EXPECT_EQ(check.column_text(0), "ok");
  std::vector<std::int64_t> taps;
  sqlite::Statement s = db.prepare("SELECT tap FROM taps WHERE job_id = 1 ORDER BY tap");
  while (s.step()) taps.push_back(s.column_int64(0));
  sqlite::Statement done = db.prepare("SELECT taps_done FROM jobs WHERE id = 1");
  EXPECT_TRUE(done.step());
  EXPECT_EQ(done.column_int64(0), static_cast<std::int64_t>(taps.size()));
  return taps;
}

TEST(Crash, KilledInsideCommitsResumesToTheUninterruptedSeries) {
  TempDir dir;
  constexpr int kTaps = 12;
  const std::string scene = test_support::small_scene(kTaps, 1);  // a checkpoint every tap
  const std::vector<double> reference = test_support::reference_phi(scene, dir.path().string());
  const std::string db = dir.file("server.sqlite");
  const std::string log = dir.file("server.log");
  const std::string name = "jobs/1";
  // Every commit of the server syncs its WAL once: the first server's are the schema, the
  // job, its start, then a tap and a checkpoint per tap; a restart's are its recovery
  // (requeue, truncation to the checkpoint, running) and then the taps again. The crash
  // points below hit the first server's tapping, a restart's recovery, and the tapping after
  // recovery; they are the same commits on every run (all the writes are the server's own),
  // and the stored taps after them were measured as 2, 2, 2, 2, 2, 4.
  const std::vector<int> crash_at = {8, 2, 4, 5, 6, 7};
  for (std::size_t round = 0; round < crash_at.size(); ++round) {
    const int sync = crash_at[round];
    ServerProcess server(
        db, log, {"--workers", "1"},
        {"LD_PRELOAD=" EDWARDS_CRASH_SHIM, "EDWARDS_CRASH_AT_SYNC=" + std::to_string(sync)},
        /*wait_listening=*/round == 0);
    if (round == 0) {
      const auto jobs = v1::Jobs::NewStub(server.channel());
      grpc::ClientContext context;
      v1::SubmitJobRequest request;
      request.set_scene_json(scene);
      v1::Job job;
      ASSERT_TRUE(jobs->SubmitJob(&context, request, &job).ok());
      ASSERT_EQ(job.name(), name);
    }
    ASSERT_EQ(server.wait_for_signal(120), SIGKILL) << "sync " << sync << ": " << server.log();
    const std::vector<std::int64_t> taps = stored_tap_numbers(db);
    for (std::size_t i = 0; i < taps.size(); ++i) {
      ASSERT_EQ(taps[i], static_cast<std::int64_t>(i + 1)) << "sync " << sync;
    }
    ASSERT_LT(taps.size(), static_cast<std::size_t>(kTaps)) << "the job ended before the crash";
  }
  ServerProcess server(db, log, {"--workers", "1"});
  const auto channel = server.channel();
  const auto jobs = v1::Jobs::NewStub(channel);
  EXPECT_EQ(test_support::watch_to_end(*jobs, name).messages.back().state(), v1::Job::SUCCEEDED);
  EXPECT_EQ(test_support::stored_phi(channel, name), reference);
  const std::string text = server.log();
  std::size_t crashes = 0;
  for (std::size_t at = text.find("crash_in_fsync: SIGKILL"); at != std::string::npos;
       at = text.find("crash_in_fsync: SIGKILL", at + 1)) {
    ++crashes;
  }
  EXPECT_EQ(crashes, crash_at.size()) << text;
}

}  // namespace
}  // namespace edwards
