#include "server/job_folder.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/experiment/build_world.h"
#include "engine/experiment/checkpoint.h"
#include "engine/experiment/scene.h"
#include "engine/experiment/tapping.h"
#include "server/identity_hash.h"
#include "storage/tap_table.h"

namespace edwards::server {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

constexpr const char* kScene = "scene.json";
constexpr const char* kTaps = "taps.csv";
constexpr const char* kCheckpoint = "checkpoint.bin";
constexpr const char* kJob = "job.json";
constexpr std::size_t kMaxRequestIdLength = 200;  // as SubmitJob's

std::optional<std::string> read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (!fs::exists(path)) return std::nullopt;
    throw std::runtime_error("cannot read " + path.string() + ": " + std::strerror(errno));
  }
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error("cannot read " + path.string());
  return text;
}

void check_io(bool ok, const std::string& what, const fs::path& path) {
  if (!ok) throw std::runtime_error(what + " " + path.string() + ": " + std::strerror(errno));
}

// Written and fsync'ed, so the rename that publishes the folder never exposes an empty file.
void write_synced(const fs::path& path, const std::string& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  check_io(fd >= 0, "cannot write", path);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int saved = errno;
      ::close(fd);
      errno = saved;
      check_io(false, "cannot write", path);
    }
    done += static_cast<std::size_t>(n);
  }
  const bool synced = ::fsync(fd) == 0;
  check_io(::close(fd) == 0 && synced, "cannot write", path);
}

void sync_directory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // best effort: the files themselves are synced
  ::fsync(fd);
  ::close(fd);
}

std::string file_in(const std::string& dir, const char* name) {
  return (fs::path(dir) / name).string();
}

// ---- export ----------------------------------------------------------------------------------

Json runs_json(const std::vector<JobRun>& runs, std::int32_t taps_done) {
  Json out = Json::array();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const JobRun& r = runs[i];
    const std::int32_t last = i + 1 < runs.size() ? runs[i + 1].first_tap - 1 : taps_done;
    if (last < r.first_tap) continue;  // measured nothing (yet)
    Json j;
    j["first_tap"] = r.first_tap;
    j["last_tap"] = last;
    j["code_version"] = r.code_version;
    j["started_ms"] = r.started_ms;
    j["stopped_ms"] = r.stopped_ms != 0 ? Json(r.stopped_ms) : Json(nullptr);
    out.push_back(j);
  }
  return out;
}

Json job_json(const JobRecord& job, std::int32_t taps, std::optional<std::int32_t> checkpoint_tap,
              const std::vector<JobRun>& runs) {
  Json j;
  j["format"] = kJobFolderFormat;
  j["name"] = job.name;
  j["request_id"] = job_folder_request_id(job);
  j["state"] = std::string(to_string(job.state));
  j["error_message"] = job.error_message;
  j["seed"] = job.seed;
  j["priority"] = job.priority;
  Json labels = Json::object();
  for (const auto& [k, v] : job.labels) labels[k] = v;
  j["labels"] = labels;
  j["taps_total"] = job.taps_total;
  j["taps_done"] = taps;
  j["checkpoint_tap"] = checkpoint_tap ? Json(*checkpoint_tap) : Json(nullptr);
  j["code_version"] = job.code_version;
  j["created_ms"] = job.created_ms;
  j["started_ms"] = job.started_ms;
  j["finished_ms"] = job.finished_ms;
  j["runs"] = runs_json(runs, taps);
  return j;
}

// The stress and segregation columns: when the scene measures them, and whenever a stored tap
// has them (so that nothing stored is dropped).
TapTableColumns columns_of(const JobRecord& job, const std::vector<TapRecord>& taps) {
  TapTableColumns c;
  try {
    const Scene scene = parse_scene(nlohmann::json::parse(job.scene_json));
    c.stress = scene.measure.stress;
    c.segregation = scene.measure.segregation;
  } catch (const std::exception&) {
    // A scene stored before a stricter parser: the taps decide.
  }
  for (const TapRecord& t : taps) {
    c.stress = c.stress || t.stress.has_value();
    c.segregation = c.segregation || t.segregation.has_value();
  }
  return c;
}

// Checks what `dir` holds now: nothing, or a folder of the job known as `request_id` with at
// most `taps` taps. Throws JobFolderError otherwise.
void check_replaceable(const fs::path& dir, const std::string& request_id, std::int32_t taps,
                       std::int64_t id) {
  if (!fs::exists(dir)) return;
  if (!fs::is_directory(dir)) {
    throw JobFolderError(dir.string() + ": exists and is not a folder");
  }
  if (fs::is_empty(dir)) return;
  const std::optional<std::string> text = read_file(dir / kJob);
  if (!text) {
    throw JobFolderError(dir.string() + ": not empty and holds no " + kJob +
                         ": not a job folder, not replaced");
  }
  const nlohmann::json old = nlohmann::json::parse(*text, nullptr, false);
  if (!old.is_object() || !old.contains("request_id") || !old["request_id"].is_string()) {
    throw JobFolderError((dir / kJob).string() + ": request_id: unreadable, not replaced");
  }
  if (old["request_id"].get<std::string>() != request_id) {
    throw JobFolderError(dir.string() + " holds another job (request_id '" +
                         old["request_id"].get<std::string>() + "', job " + std::to_string(id) +
                         " is '" + request_id + "'): not replaced");
  }
  const std::optional<std::string> csv = read_file(dir / kTaps);
  const auto old_taps =
      csv ? static_cast<std::int32_t>(std::count(csv->begin(), csv->end(), '\n')) - 1 : 0;
  if (old_taps > taps) {
    throw JobFolderError(dir.string() + " holds " + std::to_string(old_taps) + " taps, job " +
                         std::to_string(id) + " only " + std::to_string(taps) +
                         ": not replaced (a job resumed from an earlier checkpoint measures "
                         "the later taps again; export it when it has caught up)");
  }
}

// `from` takes the place of `to`, which may exist: exchanged in one step where the file system
// allows it, then the old folder (now at `from`) is removed.
void publish(const fs::path& from, const fs::path& to) {
  if (!fs::exists(to)) {
    check_io(std::rename(from.c_str(), to.c_str()) == 0, "cannot rename to", to);
    return;
  }
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_EXCHANGE) != 0) {
    check_io(errno == EINVAL || errno == ENOSYS, "cannot replace", to);
    // No exchange here: move the old one aside first (a crash in between leaves it there).
    const fs::path aside = from.string() + ".old";
    fs::remove_all(aside);
    check_io(std::rename(to.c_str(), aside.c_str()) == 0, "cannot move aside", to);
    check_io(std::rename(from.c_str(), to.c_str()) == 0, "cannot rename to", to);
    fs::remove_all(aside);
    return;
  }
  fs::remove_all(from);
}

// ---- import ----------------------------------------------------------------------------------

// The fields of job.json, each read with its name in the error.
class JobJsonReader {
 public:
  JobJsonReader(const nlohmann::json& j, std::string file) : j_(j), file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw JobFolderError(file_ + ": " + key + ": " + what);
  }
  const nlohmann::json& at(const std::string& key) const {
    if (!j_.contains(key)) fail(key, "missing");
    return j_[key];
  }
  std::string text(const std::string& key) const {
    const nlohmann::json& v = at(key);
    if (!v.is_string()) fail(key, "not a string");
    return v.get<std::string>();
  }
  std::int64_t integer(const nlohmann::json& v, const std::string& key, std::int64_t lo,
                       std::int64_t hi) const {
    if (!v.is_number_integer()) fail(key, "not a whole number");
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi)) {
      fail(key, "out of range");
    }
    const auto n = v.get<std::int64_t>();
    if (n < lo || n > hi) {
      fail(key,
           std::to_string(n) + " is not in " + std::to_string(lo) + " … " + std::to_string(hi));
    }
    return n;
  }
  std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi) const {
    return integer(at(key), key, lo, hi);
  }
  std::optional<std::int64_t> nullable(const nlohmann::json& v, const std::string& key,
                                       std::int64_t lo, std::int64_t hi) const {
    if (v.is_null()) return std::nullopt;
    return integer(v, key, lo, hi);
  }

 private:
  const nlohmann::json& j_;
  std::string file_;
};

constexpr std::int64_t kMaxInt32 = std::numeric_limits<std::int32_t>::max();
constexpr std::int64_t kMaxInt64 = std::numeric_limits<std::int64_t>::max();

struct FolderJob {
  ImportedJob job;
  std::int32_t taps_done = 0;
  std::optional<std::int32_t> checkpoint_tap;
};

FolderJob read_job_json(const std::string& file, const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw JobFolderError(file + ": not a JSON object");
  const JobJsonReader r(j, file);
  static const std::set<std::string> kKeys = {
      "format",     "name",       "request_id",  "state",     "error_message", "seed",
      "priority",   "labels",     "taps_total",  "taps_done", "code_version",  "checkpoint_tap",
      "created_ms", "started_ms", "finished_ms", "runs"};
  for (const auto& [key, value] : j.items()) {
    if (kKeys.count(key) == 0) r.fail(key, "unknown key");
  }
  if (r.text("format") != kJobFolderFormat) {
    r.fail("format", "'" + r.text("format") + "', this edwards reads '" + kJobFolderFormat + "'");
  }
  FolderJob f;
  ImportedJob& ij = f.job;
  NewJob& job = ij.job;
  job.name = r.text("name");
  job.request_id = r.text("request_id");
  if (job.request_id.empty() || job.request_id.size() > kMaxRequestIdLength) {
    r.fail("request_id", "empty or longer than 200 characters");
  }
  const std::optional<JobState> state = job_state_from_string(r.text("state"));
  if (!state) r.fail("state", "'" + r.text("state") + "' is not a job state");
  // An unfinished job is queued to resume; one exported while running was that too.
  ij.state = is_terminal(*state) ? *state : JobState::kQueued;
  ij.error_message = r.text("error_message");
  const nlohmann::json& seed = r.at("seed");
  if (!seed.is_number_unsigned()) r.fail("seed", "not a whole number >= 0");
  job.seed = seed.get<std::uint64_t>();
  job.priority = static_cast<std::int32_t>(r.integer("priority", -kMaxInt32 - 1, kMaxInt32));
  const nlohmann::json& labels = r.at("labels");
  if (!labels.is_object()) r.fail("labels", "not an object");
  for (const auto& [k, v] : labels.items()) {
    if (!v.is_string() || !valid_label_text(k, false) ||
        !valid_label_text(v.get<std::string>(), true)) {
      r.fail("labels", "'" + k + "': keys and values are up to 63 of a-z 0-9 _ -");
    }
    job.labels[k] = v.get<std::string>();
  }
  job.taps_total = static_cast<std::int32_t>(r.integer("taps_total", 1, kMaxInt32));
  f.taps_done = static_cast<std::int32_t>(r.integer("taps_done", 0, job.taps_total));
  const auto checkpoint = r.nullable(r.at("checkpoint_tap"), "checkpoint_tap", 0, f.taps_done);
  if (checkpoint) f.checkpoint_tap = static_cast<std::int32_t>(*checkpoint);
  job.code_version = r.text("code_version");
  ij.created_ms = r.integer("created_ms", 0, kMaxInt64);
  ij.started_ms = r.integer("started_ms", 0, kMaxInt64);
  ij.finished_ms = r.integer("finished_ms", 0, kMaxInt64);
  const nlohmann::json& runs = r.at("runs");
  if (!runs.is_array()) r.fail("runs", "not an array");
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::string key = "runs[" + std::to_string(i) + "]";
    const nlohmann::json& run = runs[i];
    if (!run.is_object()) r.fail(key, "not an object");
    for (const char* k : {"first_tap", "last_tap", "code_version", "started_ms", "stopped_ms"}) {
      if (!run.contains(k)) r.fail(key + "." + k, "missing");
    }
    JobRun jr;
    const std::int64_t first_min = ij.runs.empty() ? 1 : ij.runs.back().first_tap + 1;
    jr.first_tap = static_cast<std::int32_t>(
        r.integer(run["first_tap"], key + ".first_tap", first_min, f.taps_done));
    // last_tap is the next run's first tap - 1, or the last tap: derived again on export.
    r.integer(run["last_tap"], key + ".last_tap", jr.first_tap, f.taps_done);
    if (!run["code_version"].is_string()) r.fail(key + ".code_version", "not a string");
    jr.code_version = run["code_version"].get<std::string>();
    jr.started_ms = r.integer(run["started_ms"], key + ".started_ms", 0, kMaxInt64);
    jr.stopped_ms = r.nullable(run["stopped_ms"], key + ".stopped_ms", 0, kMaxInt64).value_or(0);
    ij.runs.push_back(jr);
  }
  return f;
}

}  // namespace

std::string job_folder_request_id(const JobRecord& job) {
  if (!job.request_id.empty()) return job.request_id;
  return "job-" + identity_hash({job.scene_json, std::to_string(job.seed), job.code_version,
                                 std::to_string(job.created_ms)});
}

ExportResult export_job_folder(const Store& store, std::int64_t id, const std::string& dir) {
  const std::optional<StoredJob> stored = store.stored_job(id);
  if (!stored) throw JobFolderError("job " + std::to_string(id) + ": no such job");
  const JobRecord& job = stored->record;
  ExportResult result;
  result.job = job;
  result.taps = static_cast<std::int32_t>(stored->taps.size());
  // The newest checkpoint that decodes: the one a worker would resume from.
  const std::string* blob = nullptr;
  for (const auto& [tap, b] : stored->checkpoints) {
    try {
      decode_checkpoint(b);
      result.checkpoint_tap = tap;
      blob = &b;
      break;
    } catch (const std::invalid_argument&) {
    }
  }
  fs::path target = fs::absolute(fs::path(dir)).lexically_normal();
  if (!target.has_filename()) target = target.parent_path();  // "DIR/"
  const fs::path parent = target.parent_path();
  const std::string request_id = job_folder_request_id(job);
  check_replaceable(target, request_id, result.taps, id);

  fs::create_directories(parent);
  // Hidden, next to the folder (the same file system, so the rename is one step).
  std::string temp_name = target.filename().string();
  temp_name.insert(0, 1, '.');
  temp_name += ".export-" + std::to_string(::getpid()) + ".tmp";
  const fs::path temp = parent / temp_name;
  fs::remove_all(temp);
  try {
    fs::create_directory(temp);
    write_synced(temp / kScene, job.scene_json);
    write_synced(temp / kTaps, tap_table(stored->taps, columns_of(job, stored->taps)));
    if (blob) write_synced(temp / kCheckpoint, *blob);
    write_synced(temp / kJob,
                 job_json(job, result.taps, result.checkpoint_tap, stored->runs).dump(2) + "\n");
    sync_directory(temp);
    publish(temp, target);
    sync_directory(parent);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(temp, ec);
    throw;
  }
  return result;
}

ImportedJob read_job_folder(const std::string& dir) {
  if (!fs::is_directory(dir)) throw JobFolderError(dir + ": not a folder");
  const std::string job_file = file_in(dir, kJob);
  const std::string scene_file = file_in(dir, kScene);
  const std::string taps_file = file_in(dir, kTaps);
  const std::string checkpoint_file = file_in(dir, kCheckpoint);

  const std::optional<std::string> job_text = read_file(job_file);
  if (!job_text) throw JobFolderError(job_file + ": missing");
  FolderJob f = read_job_json(job_file, *job_text);
  NewJob& job = f.job.job;

  const std::optional<std::string> scene_text = read_file(scene_file);
  if (!scene_text) throw JobFolderError(scene_file + ": missing");
  Scene scene;
  try {
    scene = parse_scene(nlohmann::json::parse(*scene_text));
  } catch (const nlohmann::json::exception& e) {
    throw JobFolderError(scene_file + ": not JSON: " + e.what());
  } catch (const SceneError& e) {
    throw JobFolderError(scene_file + ": " + e.what());
  }
  if (scene.protocol.kind == ProtocolKind::kNone) {
    throw JobFolderError(scene_file + ": protocol.kind: not a tapping scene");
  }
  job.scene_json = *scene_text;
  job.facts = scene_facts(scene);
  const auto mismatch = [&](const std::string& key, const std::string& got,
                            const std::string& scene_value) {
    throw JobFolderError(job_file + ": " + key + ": " + got + ", but " + scene_file + " has " +
                         scene_value);
  };
  if (job.name != scene.name) mismatch("name", "'" + job.name + "'", "'" + scene.name + "'");
  if (job.seed != scene.seed) {
    mismatch("seed", std::to_string(job.seed), std::to_string(scene.seed));
  }
  if (job.taps_total != scene.protocol.taps) {
    mismatch("taps_total", std::to_string(job.taps_total),
             "protocol.taps " + std::to_string(scene.protocol.taps));
  }

  const std::optional<std::string> taps_text = read_file(taps_file);
  if (!taps_text) throw JobFolderError(taps_file + ": missing");
  try {
    f.job.taps = parse_tap_table(*taps_text).taps;
  } catch (const TapTableError& e) {
    throw JobFolderError(taps_file + ": " + e.what());
  }
  const auto taps = static_cast<std::int32_t>(f.job.taps.size());
  if (taps != f.taps_done) {
    throw JobFolderError(taps_file + ": " + std::to_string(taps) + " taps, but " + job_file +
                         " has taps_done " + std::to_string(f.taps_done));
  }
  if (f.job.state == JobState::kSucceeded && taps != job.taps_total) {
    throw JobFolderError(job_file + ": state: SUCCEEDED with " + std::to_string(taps) + " of " +
                         std::to_string(job.taps_total) + " taps");
  }

  const std::optional<std::string> blob = read_file(checkpoint_file);
  if (blob) {
    if (!f.checkpoint_tap) {
      throw JobFolderError(job_file + ": checkpoint_tap: null, but there is " + checkpoint_file);
    }
    Checkpoint checkpoint;
    try {
      checkpoint = decode_checkpoint(*blob);
    } catch (const std::invalid_argument& e) {
      throw JobFolderError(checkpoint_file + ": " + e.what());
    }
    if (checkpoint.taps_done != *f.checkpoint_tap) {
      throw JobFolderError(checkpoint_file + ": taken after tap " +
                           std::to_string(checkpoint.taps_done) + ", but " + job_file +
                           " has checkpoint_tap " + std::to_string(*f.checkpoint_tap));
    }
    try {
      World world = build_world(scene);
      TappingRun run(scene, world);
      run.restore(checkpoint);
    } catch (const std::exception& e) {
      throw JobFolderError(checkpoint_file + ": does not fit " + scene_file + ": " + e.what());
    }
    f.job.checkpoints.emplace_back(*f.checkpoint_tap, *blob);
  } else {
    if (f.checkpoint_tap) {
      throw JobFolderError(checkpoint_file + ": missing, but " + job_file + " has checkpoint_tap " +
                           std::to_string(*f.checkpoint_tap));
    }
    // Without a checkpoint a worker would start over and delete the taps.
    if (f.job.state == JobState::kQueued && taps > 0) {
      throw JobFolderError(checkpoint_file + ": missing, but the unfinished job has " +
                           std::to_string(taps) + " taps, which resuming needs it for");
    }
  }
  return f.job;
}

ImportResult store_job_folder(Store& store, const ImportedJob& job, const std::string& dir) {
  const auto [record, inserted] = store.import_job(job);
  if (!inserted && record.scene_json != job.job.scene_json) {
    throw JobFolderError(file_in(dir, kJob) + ": request_id: '" + job.job.request_id +
                         "' is already jobs/" + std::to_string(record.id) +
                         ", a job of another scene");
  }
  return {record, inserted};
}

ImportResult import_job_folder(Store& store, const std::string& dir) {
  return store_job_folder(store, read_job_folder(dir), dir);
}

}  // namespace edwards::server
