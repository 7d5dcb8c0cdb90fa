#pragma once

#include <cstdint>
#include <string>

#include "engine/experiment/tap_record.h"
#include "server/store.h"

namespace edwards::server {

// Commits each tap and checkpoint of one job to the store as the engine reports it: the
// workers' sink, and the tests' that build a job's history as a worker would.
class StoreSink : public TapSink {
 public:
  StoreSink(Store& store, std::int64_t id) : store_(store), id_(id) {}
  void on_tap(const TapRecord& tap) override { store_.append_tap(id_, tap); }
  void on_checkpoint(std::int32_t tap, const std::string& blob) override {
    store_.save_checkpoint(id_, tap, blob);
  }

 private:
  Store& store_;
  std::int64_t id_;
};

}  // namespace edwards::server
