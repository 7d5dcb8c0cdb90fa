#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/experiment/run_store.h"
#include "server/store.h"

namespace edwards::server {

// One job of the store as the RunStore of its Run: each tap and checkpoint is committed as the
// engine reports it. The workers' store, and the tests' that build a job's history as a worker
// would.
class JobRunStore : public RunStore {
 public:
  JobRunStore(Store& store, std::int64_t id) : store_(store), id_(id) {}
  void on_tap(const TapRecord& tap) override { store_.append_tap(id_, tap); }
  void on_checkpoint(std::int32_t tap, const std::string& blob) override {
    store_.save_checkpoint(id_, tap, blob);
  }
  std::vector<StoredCheckpoint> checkpoints() const override {
    std::vector<StoredCheckpoint> result;
    for (auto& [tap, blob] : store_.checkpoints(id_)) {
      result.push_back(StoredCheckpoint{tap, std::move(blob)});
    }
    return result;
  }
  std::int32_t taps_stored() const override {
    const std::optional<JobRecord> record = store_.job(id_);
    if (!record) throw std::runtime_error("job " + std::to_string(id_) + " is not in the store");
    return record->taps_done;
  }
  void truncate_taps_after(std::int32_t tap) override { store_.truncate_taps_after(id_, tap); }

 private:
  Store& store_;
  std::int64_t id_;
};

}  // namespace edwards::server
