// Job folders (edwards export / import) on real stores: a round trip gives the same files, an
// imported unfinished job is resumed by the real edwardsd into the series of an uninterrupted
// run, damaged folders are refused naming the file and field with nothing stored.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <thread>

#include "engine/experiment/build_world.h"
#include "engine/experiment/checkpoint.h"
#include "engine/experiment/scene.h"
#include "engine/experiment/tapping.h"
#include "server/job_folder.h"
#include "server/job_run_store.h"
#include "server/store.h"
#include "server_process.h"
#include "storage/sqlite.h"
#include "tests/unit/temp_dir.h"

namespace edwards::server {
namespace {

namespace fs = std::filesystem;
using test_support::TempDir;

constexpr int kTaps = 8;

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::int64_t job_count(const Store& store) {
  return static_cast<std::int64_t>(store.list_jobs({}, 0, 1000).size());
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

// A job of the small scene run here until `stop_after` taps, then stopped (checkpointed) and
// queued as a worker leaves it; its run recorded under the version "test-1".
std::int64_t partly_run_job(Store& store, const std::string& scene_json, int stop_after,
                            const std::string& request_id = "campaign/t/small") {
  const Scene scene = parse_scene(nlohmann::json::parse(scene_json));
  NewJob job{"server-test", scene_json, request_id,        3, {{"campaign", "t"}}, kTaps,
             "test-1",      11,         scene_facts(scene)};
  const std::int64_t id = store.insert_job(job).first.id;
  World world = build_world(scene);
  TappingRun run(scene, world);
  store.start_run(id, 1, "test-1");
  store.mark_running(id);
  JobRunStore sink(store, id);
  std::atomic<bool> stop{false};
  TappingOptions options;
  options.sinks.push_back(&sink);
  options.stop = &stop;
  options.on_tap = [&](const TapRecord& t) {
    if (t.tap >= stop_after) stop.store(true);
  };
  run.run(options);
  store.mark_queued(id);
  return id;
}

class JobFolderTest : public ::testing::Test {
 protected:
  JobFolderTest()
      : scene_(test_support::small_scene(kTaps, 3)),
        store_(dir_.file("a.sqlite")),
        id_(partly_run_job(store_, scene_, 4)) {}

  fs::path folder(const std::string& name) const { return dir_.path() / name; }

  TempDir dir_;
  std::string scene_;
  Store store_;
  std::int64_t id_;
};

TEST_F(JobFolderTest, ExportImportExportGivesTheSameFiles) {
  const ExportResult first = export_job_folder(store_, id_, folder("one").string());
  EXPECT_EQ(first.taps, 4);
  ASSERT_TRUE(first.checkpoint_tap);
  EXPECT_EQ(*first.checkpoint_tap, 4);  // the stop's checkpoint
  EXPECT_EQ(read(folder("one") / "scene.json"), scene_);
  const nlohmann::json job = nlohmann::json::parse(read(folder("one") / "job.json"));
  EXPECT_EQ(job["format"], kJobFolderFormat);
  EXPECT_EQ(job["request_id"], "campaign/t/small");
  EXPECT_EQ(job["state"], "QUEUED");
  EXPECT_EQ(job["priority"], 3);
  EXPECT_EQ(job["labels"]["campaign"], "t");
  EXPECT_EQ(job["taps_done"], 4);
  EXPECT_EQ(job["runs"].size(), 1u);
  EXPECT_EQ(job["runs"][0]["last_tap"], 4);
  EXPECT_EQ(job["runs"][0]["code_version"], "test-1");

  Store other(dir_.file("b.sqlite"));
  const ImportResult imported = import_job_folder(other, folder("one").string());
  ASSERT_TRUE(imported.imported);
  EXPECT_EQ(imported.job.state, JobState::kQueued);
  EXPECT_EQ(imported.job.taps_done, 4);
  EXPECT_EQ(imported.job.summary.mean, store_.job(id_)->summary.mean);
  export_job_folder(other, imported.job.id, folder("two").string());
  for (const char* file : {"scene.json", "taps.csv", "checkpoint.bin", "job.json"}) {
    EXPECT_EQ(read(folder("one") / file), read(folder("two") / file)) << file;
  }

  // Idempotent: the same folder again stores nothing.
  const ImportResult again = import_job_folder(other, folder("one").string());
  EXPECT_FALSE(again.imported);
  EXPECT_EQ(again.job.id, imported.job.id);
  EXPECT_EQ(job_count(other), 1);
}

TEST_F(JobFolderTest, AJobWithoutRequestIdGetsOneFromItsIdentity) {
  const std::int64_t id = partly_run_job(store_, scene_, 1, "");
  export_job_folder(store_, id, folder("plain").string());
  const std::string rid =
      nlohmann::json::parse(read(folder("plain") / "job.json"))["request_id"].get<std::string>();
  EXPECT_EQ(rid.rfind("job-", 0), 0u);
  EXPECT_EQ(rid, job_folder_request_id(*store_.job(id)));
  Store other(dir_.file("b.sqlite"));
  EXPECT_TRUE(import_job_folder(other, folder("plain").string()).imported);
  EXPECT_FALSE(import_job_folder(other, folder("plain").string()).imported);
}

TEST_F(JobFolderTest, ARequestIdTakenByAJobOfAnotherSceneIsRefused) {
  export_job_folder(store_, id_, folder("one").string());
  Store other(dir_.file("b.sqlite"));
  other.insert_job(NewJob{"x", "{}", "campaign/t/small", 0, {}, 1, "v", 1, {}});
  const std::string e = error_of([&] { import_job_folder(other, folder("one").string()); });
  EXPECT_NE(e.find("one/job.json: request_id: 'campaign/t/small' is already jobs/1, a job of "
                   "another scene"),
            std::string::npos)
      << e;
  EXPECT_EQ(job_count(other), 1);
}

TEST_F(JobFolderTest, EdwardsdResumesAnImportedJobIntoTheUninterruptedSeries) {
  export_job_folder(store_, id_, folder("one").string());
  const std::string db = dir_.file("c.sqlite");
  std::int64_t id = 0;
  {
    Store other(db);
    id = import_job_folder(other, folder("one").string()).job.id;
  }
  std::vector<double> phi;
  {
    test_support::ServerProcess server(db, dir_.file("server.log"), {"--workers", "1"});
    const auto jobs = v1::Jobs::NewStub(server.channel());
    const test_support::WatchResult watch =
        test_support::watch_to_end(*jobs, "jobs/" + std::to_string(id));
    ASSERT_FALSE(watch.messages.empty());
    EXPECT_EQ(watch.messages.back().state(), v1::Job::SUCCEEDED) << server.log();
    phi = test_support::stored_phi(server.channel(), "jobs/" + std::to_string(id));
    EXPECT_NE(server.log().find("resumed from tap 4"), std::string::npos) << server.log();
    EXPECT_EQ(server.terminate(), 0);
  }
  EXPECT_EQ(phi, test_support::reference_phi(scene_, dir_.path().string()));
  const StoredJob stored = *Store(db).stored_job(id);
  ASSERT_EQ(stored.runs.size(), 2u);
  EXPECT_EQ(stored.runs[0].code_version, "test-1");
  EXPECT_EQ(stored.runs[1].first_tap, 5);
  EXPECT_NE(stored.runs[1].code_version, "test-1");  // edwardsd's own version
  EXPECT_NE(stored.runs[1].stopped_ms, 0);
}

// The resume rule of every driver (experiment/run.h), here the server's: a newest checkpoint
// that does not decode is skipped for the one before it, and the series is still the
// uninterrupted one. (tests/unit/test_run.cpp checks the same on a run file.)
TEST_F(JobFolderTest, EdwardsdResumesFromTheOlderCheckpointWhenTheNewestIsDamaged) {
  ASSERT_GE(store_.checkpoints(id_).size(), 2u);
  ASSERT_EQ(store_.checkpoints(id_).front().first, 4);
  {
    sqlite::Database db(dir_.file("a.sqlite"), SQLITE_OPEN_READWRITE);
    db.exec("UPDATE checkpoints SET blob = substr(blob, 1, 100) WHERE tap = 4");
  }
  std::vector<double> phi;
  {
    test_support::ServerProcess server(dir_.file("a.sqlite"), dir_.file("server.log"),
                                       {"--workers", "1"});
    const auto jobs = v1::Jobs::NewStub(server.channel());
    const test_support::WatchResult watch =
        test_support::watch_to_end(*jobs, "jobs/" + std::to_string(id_));
    ASSERT_FALSE(watch.messages.empty());
    EXPECT_EQ(watch.messages.back().state(), v1::Job::SUCCEEDED) << server.log();
    phi = test_support::stored_phi(server.channel(), "jobs/" + std::to_string(id_));
    EXPECT_NE(server.log().find("unusable checkpoint (tap 4: "), std::string::npos) << server.log();
    EXPECT_NE(server.log().find("resumed from tap 3"), std::string::npos) << server.log();
    EXPECT_EQ(server.terminate(), 0);
  }
  EXPECT_EQ(phi, test_support::reference_phi(scene_, dir_.path().string()));
}

TEST_F(JobFolderTest, ImportAndExportWorkWhileEdwardsdServesTheDatabase) {
  export_job_folder(store_, id_, folder("one").string());
  const std::string db = dir_.file("served.sqlite");
  test_support::ServerProcess server(db, dir_.file("server.log"), {"--workers", "1"});
  Store other(db);
  const ImportResult r = import_job_folder(other, folder("one").string());
  ASSERT_TRUE(r.imported);
  const auto jobs = v1::Jobs::NewStub(server.channel());
  grpc::ClientContext context;
  v1::GetJobRequest request;
  request.set_name("jobs/" + std::to_string(r.job.id));
  v1::Job job;
  ASSERT_TRUE(jobs->GetJob(&context, request, &job).ok());
  EXPECT_EQ(job.state(), v1::Job::QUEUED);  // run from its checkpoint at edwardsd's next start
  EXPECT_EQ(job.taps_done(), 4);
  export_job_folder(other, r.job.id, folder("two").string());
  EXPECT_EQ(read(folder("one") / "taps.csv"), read(folder("two") / "taps.csv"));
  EXPECT_EQ(server.terminate(), 0);
}

TEST_F(JobFolderTest, DamagedFoldersAreRefusedNamingFileAndFieldWithNothingStored) {
  const fs::path good = folder("good");
  export_job_folder(store_, id_, good.string());
  Store other(dir_.file("b.sqlite"));
  const auto refused = [&](const std::function<void(const fs::path&)>& damage) {
    const fs::path bad = folder("bad");
    fs::remove_all(bad);
    fs::copy(good, bad);
    damage(bad);
    const std::string e = error_of([&] { import_job_folder(other, bad.string()); });
    EXPECT_EQ(job_count(other), 0) << e;
    return e;
  };
  const auto has = [](const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
  };

  std::string e = refused([](const fs::path& d) {
    std::string blob = read(d / "checkpoint.bin");
    blob[blob.size() / 2] = static_cast<char>(blob[blob.size() / 2] ^ 0x10);
    write(d / "checkpoint.bin", blob);
  });
  EXPECT_TRUE(has(e, "bad/checkpoint.bin: ")) << e;
  e = refused([](const fs::path& d) { fs::remove(d / "checkpoint.bin"); });
  EXPECT_TRUE(has(e, "bad/checkpoint.bin: missing")) << e;
  e = refused([&](const fs::path& d) {
    // A checkpoint of another scene (fewer grains) does not fit this one.
    TempDir elsewhere;
    Store s(elsewhere.file("x.sqlite"));
    nlohmann::json small = nlohmann::json::parse(scene_);
    small["grains"][0]["count"] = 10;
    const std::int64_t id = partly_run_job(s, small.dump(), 4);
    write(d / "checkpoint.bin", s.checkpoints(id).at(0).second);
  });
  EXPECT_TRUE(has(e, "bad/checkpoint.bin: does not fit")) << e;
  e = refused([](const fs::path& d) {
    std::string csv = read(d / "taps.csv");
    write(d / "taps.csv", csv.substr(0, csv.size() - 5));
  });
  EXPECT_TRUE(has(e, "bad/taps.csv: line 5: no newline at its end")) << e;
  e = refused([](const fs::path& d) {
    std::string csv = read(d / "taps.csv");
    const std::size_t row = csv.find("\n3,") + 3;
    write(d / "taps.csv", csv.substr(0, row) + "x" + csv.substr(row));
  });
  EXPECT_TRUE(has(e, "bad/taps.csv: line 4, column phi: not a number")) << e;
  e = refused([](const fs::path& d) {
    std::string csv = read(d / "taps.csv");
    write(d / "taps.csv", csv.substr(0, csv.rfind('\n', csv.size() - 2) + 1));  // 3 taps
  });
  EXPECT_TRUE(has(e, "bad/taps.csv: 3 taps, but")) << e;
  EXPECT_TRUE(has(e, "taps_done 4")) << e;
  const auto edit_job = [](const std::string& key, const nlohmann::json& value) {
    return [key, value](const fs::path& d) {
      nlohmann::json j = nlohmann::json::parse(read(d / "job.json"));
      j[key] = value;
      write(d / "job.json", j.dump());
    };
  };
  e = refused(edit_job("name", "other"));
  EXPECT_TRUE(has(e, "bad/job.json: name: 'other', but")) << e;
  e = refused(edit_job("state", "DONE"));
  EXPECT_TRUE(has(e, "bad/job.json: state: 'DONE' is not a job state")) << e;
  e = refused(edit_job("state", "SUCCEEDED"));
  EXPECT_TRUE(has(e, "bad/job.json: state: SUCCEEDED with 4 of 8 taps")) << e;
  e = refused(edit_job("checkpoint_tap", 2));
  EXPECT_TRUE(has(e, "bad/checkpoint.bin: taken after tap 4, but")) << e;
  e = refused(edit_job("seed", -1));
  EXPECT_TRUE(has(e, "bad/job.json: seed: ")) << e;
  e = refused(edit_job("colour", "red"));
  EXPECT_TRUE(has(e, "bad/job.json: colour: unknown key")) << e;
  e = refused([](const fs::path& d) { write(d / "job.json", "{\"format\": "); });
  EXPECT_TRUE(has(e, "bad/job.json: not a JSON object")) << e;
  e = refused([](const fs::path& d) { write(d / "scene.json", "{\"name\": \"server-test\"}"); });
  EXPECT_TRUE(has(e, "bad/scene.json: ")) << e;

  EXPECT_TRUE(import_job_folder(other, good.string()).imported);  // the good one still imports
}

TEST_F(JobFolderTest, ExportRefusesToReplaceAnotherJobOrMoreTaps) {
  export_job_folder(store_, id_, folder("one").string());
  const std::string before = read(folder("one") / "taps.csv");
  // A job resumed from an earlier checkpoint: fewer taps stored than exported before.
  store_.truncate_taps_after(id_, 2);
  std::string e = error_of([&] { export_job_folder(store_, id_, folder("one").string()); });
  EXPECT_NE(e.find("holds 4 taps, job 1 only 2: not replaced"), std::string::npos) << e;
  EXPECT_EQ(read(folder("one") / "taps.csv"), before);

  const std::int64_t other = partly_run_job(store_, scene_, 1, "another");
  e = error_of([&] { export_job_folder(store_, other, folder("one").string()); });
  EXPECT_NE(e.find("holds another job (request_id 'campaign/t/small'"), std::string::npos) << e;
  EXPECT_EQ(read(folder("one") / "taps.csv"), before);

  fs::create_directories(folder("notes"));
  write(folder("notes") / "README", "mine");
  e = error_of([&] { export_job_folder(store_, id_, folder("notes").string()); });
  EXPECT_NE(e.find("holds no job.json"), std::string::npos) << e;
  EXPECT_EQ(read(folder("notes") / "README"), "mine");

  // No temporary folders are left next to the exports.
  for (const auto& entry : fs::directory_iterator(dir_.path())) {
    EXPECT_NE(entry.path().filename().string().front(), '.') << entry.path();
  }
}

}  // namespace
}  // namespace edwards::server
