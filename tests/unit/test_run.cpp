// experiment/run: one Run for every driver, and its resume rule, on a real run file.
#include <gtest/gtest.h>

#include <atomic>

#include "engine/experiment/checkpoint.h"
#include "engine/experiment/run.h"
#include "storage/run_file.h"
#include "storage/sqlite.h"
#include "temp_dir.h"

namespace edwards {
namespace {

using test_support::TempDir;

nlohmann::json small_scene_json() {
  return nlohmann::json::parse(R"({
    "name": "run-test", "seed": 5, "box": {"width": 0.1},
    "grains": [{"count": 15, "sides": 10, "circumradius": 0.009},
               {"count": 15, "sides": 10, "circumradius": 0.00636}],
    "integrator": "verlet", "time_step": 5e-5,
    "protocol": {"kind": "negative_g", "pulse_accel": 15, "pulse_duration": 0.05,
                 "period": 0.5, "taps": 5, "preparation_time": 1.0},
    "measure": {"test_volume": {"x": 0.02, "y": 0.02, "size": 0.05}},
    "checkpoint_every": 1})");
}

std::vector<double> phi_of(const std::vector<TapRecord>& taps) {
  std::vector<double> phi;
  for (const TapRecord& t : taps) phi.push_back(t.phi);
  return phi;
}

// Runs the scene into a new run file, stopped after `stop_after` taps.
void run_into(const std::string& path, int stop_after) {
  edwards::Run run(parse_scene(small_scene_json()));
  RunFile file = RunFile::create(path, run.scene().source, run.scene().seed, "test");
  std::atomic<bool> stop{false};
  TappingOptions o;
  o.sinks = {&file};
  o.stop = &stop;
  o.on_tap = [&](const TapRecord& t) {
    if (t.tap >= stop_after) stop = true;
  };
  run.tapping().run(o);
}

// Resumes the run file to the end; returns the whole phi series.
std::vector<double> resume_to_end(const std::string& path, Resumption& resumption) {
  RunFile file = RunFile::open(path);
  edwards::Run run(parse_scene(file.scene()));
  resumption = run.resume_from(file);
  TappingOptions o;
  o.sinks = {&file};
  EXPECT_EQ(run.tapping().run(o), RunOutcome::kFinished);
  return phi_of(file.taps());
}

TEST(Run, ResumesFromTheOlderCheckpointWhenTheNewestDoesNotDecode) {
  TempDir dir;
  run_into(dir.file("whole.sqlite"), 5);
  const std::vector<double> uninterrupted = phi_of(RunFile::open(dir.file("whole.sqlite")).taps());
  ASSERT_EQ(uninterrupted.size(), 5u);

  const std::string path = dir.file("damaged.sqlite");
  run_into(path, 3);
  {
    const RunFile file = RunFile::open(path);
    ASSERT_EQ(file.checkpoints().size(), 2u);  // taps 3 (the stop's) and 2
    ASSERT_EQ(file.checkpoints()[0].tap, 3);
    sqlite::Database db(path, SQLITE_OPEN_READWRITE);
    db.exec("UPDATE checkpoints SET blob = substr(blob, 1, 100) WHERE tap = 3");
  }
  Resumption resumption;
  EXPECT_EQ(resume_to_end(path, resumption), uninterrupted);
  ASSERT_TRUE(resumption.checkpoint_tap);
  EXPECT_EQ(*resumption.checkpoint_tap, 2);
  ASSERT_EQ(resumption.unusable.size(), 1u);
  EXPECT_EQ(resumption.unusable[0].rfind("tap 3: ", 0), 0u) << resumption.unusable[0];
}

TEST(Run, RefusesToStartOverWhenNoCheckpointIsUsableAndKeepsTheTaps) {
  TempDir dir;
  const std::string path = dir.file("run.sqlite");
  run_into(path, 3);
  {
    sqlite::Database db(path, SQLITE_OPEN_READWRITE);
    db.exec("UPDATE checkpoints SET blob = 'garbage'");
  }
  RunFile file = RunFile::open(path);
  edwards::Run run(parse_scene(file.scene()));
  try {
    run.resume_from(file);
    FAIL() << "expected ResumeError";
  } catch (const ResumeError& e) {
    EXPECT_NE(std::string(e.what()).find("would delete its 3 taps"), std::string::npos) << e.what();
  }
  EXPECT_EQ(file.taps_stored(), 3);
}

TEST(Run, AFreshRunFileStartsFromTheBeginning) {
  TempDir dir;
  const std::string path = dir.file("run.sqlite");
  edwards::Run run(parse_scene(small_scene_json()));
  RunFile file = RunFile::create(path, run.scene().source, run.scene().seed, "test");
  const Resumption r = run.resume_from(file);
  EXPECT_FALSE(r.checkpoint_tap);
  EXPECT_TRUE(r.unusable.empty());
  EXPECT_EQ(run.tapping().taps_done(), 0);
  EXPECT_FALSE(run.tapping().prepared());
}

// More taps for a finished run: the series goes on as if the scene had asked for them from the
// start, bit for bit, and only the stored taps count changes.
TEST(Run, ExtendedRunEqualsALongerRunFromTheStart) {
  TempDir dir;
  nlohmann::json longer = small_scene_json();
  longer["protocol"]["taps"] = 8;
  std::vector<double> from_the_start;
  {
    edwards::Run run(parse_scene(longer));
    RunFile file =
        RunFile::create(dir.file("long.sqlite"), run.scene().source, run.scene().seed, "test");
    TappingOptions o;
    o.sinks = {&file};
    ASSERT_EQ(run.tapping().run(o), RunOutcome::kFinished);
    from_the_start = phi_of(file.taps());
  }
  ASSERT_EQ(from_the_start.size(), 8u);

  const std::string path = dir.file("extended.sqlite");
  run_into(path, 5);  // finishes: the scene asks for 5
  {
    RunFile file = RunFile::open(path);
    ASSERT_EQ(file.taps_stored(), 5);
    file.extend_to(8);
    nlohmann::json expected = small_scene_json();
    expected["protocol"]["taps"] = 8;
    EXPECT_EQ(file.scene(), expected) << "only protocol.taps changes";
  }
  Resumption resumption;
  EXPECT_EQ(resume_to_end(path, resumption), from_the_start);
  ASSERT_TRUE(resumption.checkpoint_tap);
  EXPECT_EQ(*resumption.checkpoint_tap, 5) << "the run goes on from its final checkpoint";
}

TEST(Run, ExtensionRefusesFewerTapsNamingTheFieldAndKeepsTheRun) {
  TempDir dir;
  const std::string path = dir.file("run.sqlite");
  run_into(path, 5);
  RunFile file = RunFile::open(path);
  for (const std::int32_t taps : {5, 3, -1}) {
    try {
      file.extend_to(taps);
      FAIL() << "expected SceneError for " << taps;
    } catch (const SceneError& e) {
      EXPECT_EQ(e.field(), "protocol.taps");
      EXPECT_NE(std::string(e.what()).find("not more than the run's 5 taps"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(file.scene(), small_scene_json());
  EXPECT_EQ(file.taps_stored(), 5);
}

}  // namespace
}  // namespace edwards
