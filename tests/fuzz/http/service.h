#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "server/auth.h"
#include "server/grpc_service.h"
#include "server/http_gateway.h"
#include "server/job_queue.h"
#include "server/store.h"
#include "server/worker_pool.h"

namespace edwards::fuzz {

// The stored state a refused request must leave alone.
struct StoredState {
  std::map<server::JobState, std::int64_t> jobs;
  std::size_t queued = 0;
  bool operator==(const StoredState&) const = default;
  std::int64_t total() const {
    std::int64_t n = 0;
    for (const auto& [state, count] : jobs) n += count;
    return n;
  }
};

// edwardsd without sockets or engine runs: a real Store on a temporary SQLite file (in
// /dev/shm when there is one), the queue, a WorkerPool of no workers (submitted jobs stay
// queued), the gRPC services behind an in-process channel, and the HTTP gateway on that
// channel. The store is seeded with jobs in every state, with and without enough taps to
// analyse, as main.cpp would find them.
class Service {
 public:
  static constexpr const char* kToken = "fuzz-token";
  static constexpr std::size_t kMaxQueued = 64;

  Service();
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  server::HttpGateway& gateway() { return *gateway_; }
  const nlohmann::json& scene() const { return scene_; }
  StoredState state() const;

 private:
  void seed();

  std::filesystem::path dir_;
  nlohmann::json scene_;
  std::optional<server::Store> store_;
  server::JobQueue queue_{kMaxQueued};
  server::TokenAuth auth_{kToken};
  std::atomic<bool> stopping_{false};
  std::optional<server::WorkerPool> workers_;
  std::optional<server::JobsService> jobs_;
  std::optional<server::ResultsService> results_;
  std::unique_ptr<grpc::Server> grpc_;
  std::optional<server::HttpGateway> gateway_;
};

}  // namespace edwards::fuzz
