// The SQLite run file: round trip, checkpoints, resume truncation, refusals, a killed writer.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <csignal>
#include <fstream>
#include <functional>
#include <limits>

#include "engine/experiment/tap_csv.h"
#include "storage/run_file.h"
#include "temp_dir.h"

namespace edwards {
namespace {

using test_support::TempDir;

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

nlohmann::json a_scene() {
  return nlohmann::json::parse(R"({"name": "t", "seed": 18446744073709551615,
    "box": {"width": 0.48, "height": null}, "time_step": 5e-5,
    "protocol": {"kind": "negative_g", "pulse_accel": 0.1, "taps": 3}})");
}

TapRecord a_tap(std::int32_t k) {
  TapRecord r;
  r.tap = k;
  r.phi = 0.8 + 1.0 / (3.0 * k);
  r.phi_left = std::nextafter(r.phi, 0.0);
  r.phi_right = 1e-310;  // subnormal
  r.kinetic_energy = 1.0 / 7.0 * 1e-12;
  r.at_rest = k % 2 == 1;
  r.time = 3.0 * k + 1.0 / 3.0;
  r.steps = 60000ull * static_cast<std::uint64_t>(k);
  r.relaxation_time = 2.9 - 1.0 / 11.0;
  return r;
}

void expect_same(const TapRecord& a, const TapRecord& b) {
  EXPECT_EQ(a.tap, b.tap);
  EXPECT_EQ(bits(a.phi), bits(b.phi));
  EXPECT_EQ(bits(a.phi_left), bits(b.phi_left));
  EXPECT_EQ(bits(a.phi_right), bits(b.phi_right));
  EXPECT_EQ(bits(a.kinetic_energy), bits(b.kinetic_energy));
  EXPECT_EQ(a.at_rest, b.at_rest);
  ASSERT_EQ(a.stress.has_value(), b.stress.has_value());
  if (a.stress) {
    for (std::size_t c = 0; c < 4; ++c) EXPECT_EQ(bits((*a.stress)[c]), bits((*b.stress)[c]));
  }
  ASSERT_EQ(a.segregation.has_value(), b.segregation.has_value());
  if (a.segregation) {
    ASSERT_EQ(a.segregation->heights.size(), b.segregation->heights.size());
    for (std::size_t c = 0; c < a.segregation->heights.size(); ++c) {
      EXPECT_EQ(bits(a.segregation->heights[c]), bits(b.segregation->heights[c]));
    }
    EXPECT_EQ(a.segregation->small_below, b.segregation->small_below);
    EXPECT_EQ(a.segregation->large_below, b.segregation->large_below);
  }
  EXPECT_EQ(bits(a.time), bits(b.time));
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(bits(a.relaxation_time), bits(b.relaxation_time));
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(RunFile, CreateThenOpenGivesBackSceneSeedVersionAndTapsExactly) {
  TempDir dir;
  const std::string path = dir.file("run.sqlite");
  std::vector<TapRecord> written;
  for (std::int32_t k = 1; k <= 4; ++k) written.push_back(a_tap(k));
  written[1].stress = std::array<double, 4>{-1.0 / 3.0, 5e-324, -1.7976931348623157e308, 0.1};
  written[2].segregation = SegregationProfile{{0.0, 0.1 / 3.0, 0.2}, {0, 5, 9}, {1, 2, 3}};
  written[3].phi = std::numeric_limits<double>::quiet_NaN();  // no value: NULL
  {
    RunFile run = RunFile::create(path, a_scene(), 18446744073709551615ull, "0.1.0+abc");
    for (const TapRecord& r : written) run.on_tap(r);
  }
  const RunFile run = RunFile::open(path);
  EXPECT_EQ(run.scene(), a_scene());
  EXPECT_EQ(run.seed(), 18446744073709551615ull);
  EXPECT_EQ(run.code_version(), "0.1.0+abc");
  EXPECT_EQ(run.status().status, RunStatus::kRunning);
  EXPECT_EQ(run.created_at().size(), std::string("2024-01-01T00:00:00.000Z").size());
  std::vector<TapRecord> read = run.taps();
  ASSERT_EQ(read.size(), written.size());
  for (std::size_t k = 0; k < read.size(); ++k) {
    SCOPED_TRACE(k);
    if (k == 3) {
      EXPECT_TRUE(std::isnan(read[k].phi));
      read[k].phi = written[k].phi;  // NaN != NaN; compare the rest
    }
    expect_same(read[k], written[k]);
  }
  EXPECT_FALSE(read[0].stress.has_value()) << "not measured: NULL, read back as absent";
}

TEST(RunFile, NegativeZeroReadsBackAsZero) {
  // SQLite stores a whole-valued REAL as an integer, which drops the sign of -0.0; the value
  // still compares equal (and CSV analyses agree on it).
  TempDir dir;
  TapRecord r = a_tap(1);
  r.kinetic_energy = -0.0;
  {
    RunFile run = RunFile::create(dir.file("run.sqlite"), a_scene(), 1, "v");
    run.on_tap(r);
  }
  EXPECT_EQ(RunFile::open(dir.file("run.sqlite")).taps().at(0).kinetic_energy, 0.0);
}

TEST(RunFile, StatusAndMessage) {
  TempDir dir;
  RunFile run = RunFile::create(dir.file("run.sqlite"), a_scene(), 1, "v");
  run.set_status(RunStatus::kFailed, "grain 3 left the box at t = 1.5 s");
  RunFile moved = std::move(run);  // move-only, still usable after the move
  const RunFile::Status s = RunFile::open(dir.file("run.sqlite")).status();
  EXPECT_EQ(s.status, RunStatus::kFailed);
  EXPECT_EQ(s.message, "grain 3 left the box at t = 1.5 s");
  moved.set_status(RunStatus::kFinished);
  EXPECT_EQ(moved.status().status, RunStatus::kFinished);
  EXPECT_EQ(moved.status().message, "");
}

TEST(RunFile, KeepsOnlyTheNewestCheckpoints) {
  TempDir dir;
  RunFile run = RunFile::create(dir.file("run.sqlite"), a_scene(), 1, "v");
  EXPECT_TRUE(run.checkpoints().empty());
  std::string blob("\0binary\xff state", 14);
  for (std::int32_t k = 10; k <= 50; k += 10) run.on_checkpoint(k, blob + std::to_string(k));
  const auto kept_newest_first = run.checkpoints();
  ASSERT_EQ(kept_newest_first.size(), 2u);
  EXPECT_EQ(kept_newest_first[0].tap, 50);
  EXPECT_EQ(kept_newest_first[0].blob, blob + "50") << "blobs are binary-safe";
  EXPECT_EQ(kept_newest_first[1].tap, 40);
  sqlite::Database db(dir.file("run.sqlite"), SQLITE_OPEN_READONLY);
  sqlite::Statement s = db.prepare("SELECT tap FROM checkpoints ORDER BY tap");
  std::vector<std::int64_t> kept;
  while (s.step()) kept.push_back(s.column_int64(0));
  EXPECT_EQ(kept, (std::vector<std::int64_t>{40, 50}));
}

TEST(RunFile, TruncateTapsAfterDropsLaterTapsAndCheckpoints) {
  TempDir dir;
  RunFile run = RunFile::create(dir.file("run.sqlite"), a_scene(), 1, "v");
  for (std::int32_t k = 1; k <= 7; ++k) {
    run.on_tap(a_tap(k));
    if (k % 3 == 0) run.on_checkpoint(k, "state " + std::to_string(k));
  }
  run.truncate_taps_after(3);
  const auto taps = run.taps();
  ASSERT_EQ(taps.size(), 3u);
  EXPECT_EQ(taps.back().tap, 3);
  EXPECT_EQ(run.checkpoints().front().tap, 3);
  EXPECT_EQ(run.taps_stored(), 3);
  run.on_tap(a_tap(4));  // measured again after the resume
  EXPECT_EQ(run.taps().size(), 4u);
}

TEST(RunFile, ATapStoredTwiceIsAnError) {
  TempDir dir;
  RunFile run = RunFile::create(dir.file("run.sqlite"), a_scene(), 1, "v");
  run.on_tap(a_tap(1));
  const std::string e = error_of([&] { run.on_tap(a_tap(1)); });
  EXPECT_NE(e.find("tap 1 is already stored"), std::string::npos) << e;
  run.on_tap(a_tap(2));  // the statement is usable after the failure
  EXPECT_EQ(run.taps().size(), 2u);
}

TEST(RunFile, RefusesToOverwriteAnExistingFile) {
  TempDir dir;
  const std::string path = dir.file("run.sqlite");
  { std::ofstream(path) << "precious"; }
  const std::string e = error_of([&] { (void)RunFile::create(path, a_scene(), 1, "v"); });
  EXPECT_NE(e.find(path), std::string::npos) << e;
  EXPECT_NE(e.find("already exists"), std::string::npos) << e;
  std::ifstream in(path);
  std::string content;
  in >> content;
  EXPECT_EQ(content, "precious");
}

TEST(RunFile, OpeningAMissingGarbageOrForeignFileGivesAClearError) {
  TempDir dir;
  const std::string missing = dir.file("missing.sqlite");
  EXPECT_NE(error_of([&] { (void)RunFile::open(missing); }).find("does not exist"),
            std::string::npos);

  const std::string garbage = dir.file("garbage.sqlite");
  {
    std::ofstream out(garbage);
    for (int k = 0; k < 200; ++k) out << "this is not a database\n";
  }
  std::string e = error_of([&] { (void)RunFile::open(garbage); });
  EXPECT_NE(e.find(garbage), std::string::npos) << e;
  EXPECT_NE(e.find("not an SQLite database"), std::string::npos) << e;

  const std::string foreign = dir.file("foreign.sqlite");
  {
    sqlite::Database db(foreign, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    db.exec("CREATE TABLE t (x)");
  }
  e = error_of([&] { (void)RunFile::open(foreign); });
  EXPECT_NE(e.find("not an edwards run file"), std::string::npos) << e;

  const std::string newer = dir.file("newer.sqlite");
  {
    (void)RunFile::create(newer, a_scene(), 1, "v");
    sqlite::Database db(newer, SQLITE_OPEN_READWRITE);
    db.exec("PRAGMA user_version = 2");
  }
  e = error_of([&] { (void)RunFile::open(newer); });
  EXPECT_NE(e.find("schema version 2"), std::string::npos) << e;
}

TEST(RunFile, OnlyAnEmptyFileOrDatabaseIsUnborn) {
  TempDir dir;
  const std::string empty = dir.file("empty.sqlite");
  std::ofstream(empty).close();
  EXPECT_TRUE(RunFile::is_unborn(empty));
  const std::string no_tables = dir.file("no-tables.sqlite");
  {  // What create() leaves when killed after setting WAL, before its first commit.
    sqlite::Database db(no_tables, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    db.exec("PRAGMA journal_mode = WAL");
  }
  EXPECT_TRUE(RunFile::is_unborn(no_tables));
  RunFile::remove(no_tables);
  EXPECT_FALSE(std::filesystem::exists(no_tables));

  const std::string run = dir.file("run.sqlite");
  (void)RunFile::create(run, a_scene(), 1, "v");
  EXPECT_FALSE(RunFile::is_unborn(run));
  const std::string foreign = dir.file("foreign.sqlite");
  {
    sqlite::Database db(foreign, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    db.exec("CREATE TABLE t (x)");
  }
  EXPECT_FALSE(RunFile::is_unborn(foreign));
  std::ofstream(dir.file("text.sqlite")) << "precious\n";
  EXPECT_FALSE(RunFile::is_unborn(dir.file("text.sqlite")));
  EXPECT_FALSE(RunFile::is_unborn(dir.file("missing.sqlite")));
}

TEST(RunFile, SchemaIsWalWithVersionOne) {
  TempDir dir;
  (void)RunFile::create(dir.file("run.sqlite"), a_scene(), 1, "v");
  sqlite::Database db(dir.file("run.sqlite"), SQLITE_OPEN_READONLY);
  sqlite::Statement s = db.prepare("PRAGMA journal_mode");
  ASSERT_TRUE(s.step());
  EXPECT_EQ(s.column_text(0), "wal");
  sqlite::Statement v = db.prepare("PRAGMA user_version");
  ASSERT_TRUE(v.step());
  EXPECT_EQ(v.column_int64(0), 1);
}

TEST(RunFile, AReaderSeesEachTapAsSoonAsItIsStored) {
  // The server reads a run file while the runner writes it (WAL: neither blocks the other).
  TempDir dir;
  RunFile writer = RunFile::create(dir.file("run.sqlite"), a_scene(), 1, "v");
  const RunFile reader = RunFile::open(dir.file("run.sqlite"));
  for (std::int32_t k = 1; k <= 3; ++k) {
    writer.on_tap(a_tap(k));
    EXPECT_EQ(reader.taps().size(), static_cast<std::size_t>(k));
  }
}

TEST(RunFile, AgreesWithTheCsvBitForBit) {
  // docs/running.md: analyses of TAPS.csv and of the database must agree.
  TempDir dir;
  RunFile run = RunFile::create(dir.file("run.sqlite"), a_scene(), 1, "v");
  TapCsvWriter csv(dir.file("taps.csv"), true);
  for (std::int32_t k = 1; k <= 20; ++k) {
    TapRecord r = a_tap(k);
    r.phi = std::sqrt(0.6 + 0.01 * k);
    r.stress = std::array<double, 4>{std::exp(-k / 3.0), -std::log(1.0 + k), 1e-17 * k, 0.1 * k};
    for (TapSink* sink : std::initializer_list<TapSink*>{&run, &csv}) sink->on_tap(r);
  }
  csv.close();
  const auto taps = run.taps();
  std::ifstream in(dir.file("taps.csv"));
  std::string line;
  std::getline(in, line);
  for (const TapRecord& r : taps) {
    ASSERT_TRUE(std::getline(in, line));
    std::vector<double> fields;
    for (const char* p = line.c_str();;) {
      char* end = nullptr;
      fields.push_back(std::strtod(p, &end));
      if (*end != ',') break;
      p = end + 1;
    }
    ASSERT_EQ(fields.size(), 10u) << line;
    const double expected[] = {static_cast<double>(r.tap),
                               r.phi,
                               r.phi_left,
                               r.phi_right,
                               r.kinetic_energy,
                               r.at_rest ? 1.0 : 0.0,
                               (*r.stress)[0],
                               (*r.stress)[1],
                               (*r.stress)[2],
                               (*r.stress)[3]};
    for (std::size_t c = 0; c < 10; ++c) {
      EXPECT_EQ(bits(fields[c]), bits(expected[c])) << "tap " << r.tap << " column " << c;
    }
  }
}

TEST(RunFile, AKilledWriterLeavesEveryCommittedTap) {
  TempDir dir;
  const std::string path = dir.file("run.sqlite");
  constexpr std::int32_t kTaps = 25;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The writer: no destructors, no close, killed outright after its last commit.
    try {
      auto* run = new RunFile(RunFile::create(path, a_scene(), 42, "v"));
      for (std::int32_t k = 1; k <= kTaps; ++k) {
        run->on_tap(a_tap(k));
        if (k % 10 == 0) run->on_checkpoint(k, "state " + std::to_string(k));
      }
      std::raise(SIGKILL);
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(4);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit code " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), SIGKILL);

  RunFile run = RunFile::open(path);
  EXPECT_EQ(run.seed(), 42u);
  const auto taps = run.taps();
  ASSERT_EQ(taps.size(), static_cast<std::size_t>(kTaps));
  for (std::int32_t k = 1; k <= kTaps; ++k) expect_same(taps[k - 1], a_tap(k));
  EXPECT_EQ(run.checkpoints().front().tap, 20);
  EXPECT_EQ(run.status().status, RunStatus::kRunning) << "the killed run never finished";
}

}  // namespace
}  // namespace edwards
