#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/experiment/run_store.h"
#include "engine/experiment/tap_record.h"
#include "storage/sqlite.h"

namespace edwards {

enum class RunStatus { kRunning, kFinished, kFailed };

// "running", "finished", "failed": the text stored in the run file.
std::string_view to_string(RunStatus status);

// The SQLite run file of `edwards run SCENE --out RUN.sqlite` and `edwards run --resume
// RUN.sqlite`: the scene as given, its seed and the code version, every tap, the latest
// checkpoints and the run's status. Each tap and each checkpoint is committed on its own, so a
// killed run loses at most the tap it was computing. Schema (user_version 1):
//   run(id = 1, scene TEXT JSON, seed INTEGER, code_version, created_at, status, message)
//   taps(tap INTEGER PRIMARY KEY, phi, phi_left, phi_right, kinetic_energy, at_rest,
//        sxx, sxy, syx, syy (NULL when not measured), segregation TEXT JSON or NULL,
//        time, steps, relaxation_time)
//   checkpoints(tap INTEGER PRIMARY KEY, blob BLOB, created_at)
// A value that does not exist (NaN) is NULL and reads back as NaN. Move-only.
class RunFile : public RunStore {
 public:
  static constexpr int kSchemaVersion = 1;
  // 'EDWD': marks the file as an edwards run file, so a foreign SQLite file is refused.
  static constexpr std::int32_t kApplicationId = 0x45445744;
  // Older checkpoints are deleted; the second newest is kept in case the newest is unusable.
  static constexpr int kCheckpointsKept = 2;

  // Creates a new run file with status "running". Refuses an existing path (a run file is
  // never overwritten).
  static RunFile create(const std::string& path, const nlohmann::json& scene_source,
                        std::uint64_t seed, std::string code_version);
  // Opens an existing run file for reading or resuming; checks that it is an edwards run file
  // of a schema version this build reads.
  static RunFile open(const std::string& path);
  // Whether `path` is what a create() killed before its first commit leaves: an empty file, or
  // an SQLite database without tables. It holds no run; whoever owns the path (a task under its
  // lock) may remove it and create the run again.
  static bool is_unborn(const std::string& path);
  // Deletes the file with its -wal and -shm.
  static void remove(const std::string& path);

  RunFile(RunFile&&) noexcept = default;
  RunFile& operator=(RunFile&&) noexcept = default;
  ~RunFile() override = default;

  const std::string& path() const { return db_.path(); }
  nlohmann::json scene() const;
  std::uint64_t seed() const;
  std::string code_version() const;
  std::string created_at() const;  // ISO 8601, UTC

  struct Status {
    RunStatus status = RunStatus::kRunning;
    std::string message;  // why it failed, or empty
  };
  // Raises the stored scene's protocol.taps to `taps` by the extension rule
  // (scene_with_more_taps, engine/experiment/run.h; SceneError naming protocol.taps if `taps`
  // is not more); nothing else stored changes. Resuming then measures the taps after the last.
  void extend_to(std::int32_t taps);

  Status status() const;
  void set_status(RunStatus status, const std::string& message = "");

  // All stored taps, in tap order.
  std::vector<TapRecord> taps() const;
  // The stored checkpoints (at most kCheckpointsKept), newest first.
  std::vector<StoredCheckpoint> checkpoints() const override;
  std::int32_t taps_stored() const override;
  // When the newest checkpoint was written (ISO 8601, UTC): for a finished run, its end.
  std::optional<std::string> last_checkpoint_at() const;
  // Deletes taps (and checkpoints) after `tap`: a run resumed from the checkpoint of tap
  // `tap` measures them again.
  void truncate_taps_after(std::int32_t tap) override;

  // Inserts and commits one tap; a tap already stored is an error.
  void on_tap(const TapRecord& tap) override;
  // Stores the checkpoint and drops all but the newest kCheckpointsKept, in one transaction.
  void on_checkpoint(std::int32_t tap, const std::string& blob) override;

 private:
  explicit RunFile(sqlite::Database db);
  sqlite::Statement query(std::string_view sql) const { return db_.prepare(sql); }

  sqlite::Database db_;
  sqlite::Statement insert_tap_;  // after db_: finalised before the connection closes
};

}  // namespace edwards
