#pragma once

#include <grpcpp/grpcpp.h>

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "edwards/v1/edwards.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace httplib {
class Server;
}

namespace edwards::server {

// The HTTP JSON API of shared/interfaces.md, translated to the gRPC services through an
// in-process channel (as grpc-gateway does): one implementation of every rule, status and
// token check. Messages are printed in protobuf's JSON mapping with the field names kept
// (snake_case) and every primitive field printed; errors are
// {"error": {"code", "status", "message", "field"}}.
class HttpGateway {
 public:
  // `metrics` renders GET /metrics (Prometheus text format).
  HttpGateway(std::shared_ptr<grpc::Channel> channel, std::size_t max_body_bytes,
              std::function<std::string()> metrics);
  ~HttpGateway();
  HttpGateway(const HttpGateway&) = delete;
  HttpGateway& operator=(const HttpGateway&) = delete;

  // Binds HOST:PORT (port 0: any free port) and serves on a thread of its own; returns the
  // port. Throws if the address cannot be bound.
  int start(const std::string& address);
  void stop();

 private:
  void add_routes();

  std::unique_ptr<v1::Jobs::Stub> jobs_;
  std::unique_ptr<v1::Results::Stub> results_;
  std::unique_ptr<grpc::health::v1::Health::Stub> health_;
  std::function<std::string()> metrics_;
  std::unique_ptr<httplib::Server> http_;
  std::thread thread_;
};

}  // namespace edwards::server
