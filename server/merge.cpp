#include "server/merge.h"

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <stdexcept>

#include "engine/experiment/scene.h"
#include "server/identity_hash.h"
#include "storage/run_file.h"

namespace edwards::server {
namespace {

// "2024-05-01T06:29:51.123Z" (run files' created_at) as ms since the epoch; nullopt if not.
std::optional<std::int64_t> ms_from_iso8601(const std::optional<std::string>& text) {
  if (!text) return std::nullopt;
  std::tm t{};
  double seconds = 0.0;
  if (std::sscanf(text->c_str(), "%4d-%2d-%2dT%2d:%2d:%lfZ", &t.tm_year, &t.tm_mon, &t.tm_mday,
                  &t.tm_hour, &t.tm_min, &seconds) != 6) {
    return std::nullopt;
  }
  t.tm_year -= 1900;
  t.tm_mon -= 1;
  t.tm_sec = static_cast<int>(seconds);
  const std::time_t whole = timegm(&t);
  if (whole == -1) return std::nullopt;
  return static_cast<std::int64_t>(whole) * 1000 +
         static_cast<std::int64_t>((seconds - t.tm_sec) * 1000.0 + 0.5);
}

// The I of a task file task-I.sqlite (`edwards task` names its files so).
std::optional<std::string> sweep_index_of(const std::string& path) {
  const std::string name = std::filesystem::path(path).filename().string();
  constexpr std::string_view kPrefix = "task-";
  constexpr std::string_view kSuffix = ".sqlite";
  if (name.size() <= kPrefix.size() + kSuffix.size() || name.rfind(kPrefix, 0) != 0 ||
      name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0) {
    return std::nullopt;
  }
  const std::string digits =
      name.substr(kPrefix.size(), name.size() - kPrefix.size() - kSuffix.size());
  if (digits.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  return digits;
}

// Taps 1..n in order; a finished run has all of its scene's taps.
void check_taps(const std::vector<TapRecord>& taps, RunStatus status, std::int32_t taps_total) {
  for (std::size_t i = 0; i < taps.size(); ++i) {
    if (taps[i].tap != static_cast<std::int32_t>(i) + 1) {
      throw std::runtime_error("damaged run file: tap " + std::to_string(taps[i].tap) +
                               " where tap " + std::to_string(i + 1) + " should be");
    }
  }
  if (status == RunStatus::kFinished && static_cast<std::int32_t>(taps.size()) != taps_total) {
    throw std::runtime_error("damaged run file: finished with " + std::to_string(taps.size()) +
                             " of its " + std::to_string(taps_total) + " taps");
  }
}

ImportedJob ended_job_of(const RunFile& run, const std::string& path,
                         const std::map<std::string, std::string>& labels) {
  const RunFile::Status status = run.status();
  const std::vector<TapRecord> taps = run.taps();
  const nlohmann::json source = run.scene();
  Scene scene;
  try {
    scene = parse_scene(source);
  } catch (const SceneError& e) {
    throw std::runtime_error(std::string("holds an invalid scene: ") + e.what());
  }
  if (status.status == RunStatus::kRunning) {
    throw std::runtime_error("unfinished run (status running, " + std::to_string(taps.size()) +
                             " of " + std::to_string(scene.protocol.taps) +
                             " taps): finish it first (edwards task, or edwards run --resume)");
  }
  check_taps(taps, status.status, scene.protocol.taps);

  ImportedJob ended;
  NewJob& job = ended.job;
  job.name = scene.name;
  job.scene_json = source.dump();
  job.seed = run.seed();
  job.code_version = run.code_version();
  job.taps_total = scene.protocol.taps;
  job.facts = scene_facts(scene);
  job.request_id = merge_request_id(job.scene_json, job.seed, job.code_version, run.created_at());
  job.labels["source"] = "merge";
  if (const auto index = sweep_index_of(path)) job.labels["sweep_index"] = *index;
  for (const auto& [k, v] : labels) {
    if (!valid_label_text(k, false) || !valid_label_text(v, true)) {
      throw std::runtime_error("label '" + k + "': keys and values are up to 63 of a-z 0-9 _ -");
    }
    job.labels[k] = v;
  }
  ended.state = status.status == RunStatus::kFinished ? JobState::kSucceeded : JobState::kFailed;
  ended.error_message = status.message;
  ended.created_ms = ms_from_iso8601(run.created_at()).value_or(0);
  ended.started_ms = ended.created_ms;
  ended.finished_ms = ms_from_iso8601(run.last_checkpoint_at()).value_or(0);
  ended.taps = taps;
  return ended;
}

}  // namespace

std::string merge_request_id(const std::string& scene_json, std::uint64_t seed,
                             const std::string& code_version, const std::string& created_at) {
  return "merge-" + identity_hash({scene_json, std::to_string(seed), code_version, created_at});
}

MergeResult merge_run_file(Store& store, const std::string& path,
                           const std::map<std::string, std::string>& labels) {
  try {
    const RunFile run = RunFile::open(path);
    const auto [job, imported] = store.import_job(ended_job_of(run, path, labels));
    return {job, imported};
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace edwards::server
