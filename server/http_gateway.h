#pragma once

#include <grpcpp/grpcpp.h>

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "edwards/v1/edwards.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace edwards::server {

class GatewayServer;

// One response of HttpGateway::serve, as the logger of cpp-httplib sees it: after its range
// and compression handling, so `body` is what went on the wire (none for HEAD).
struct HttpExchange {
  std::string method;  // of the request; empty when its request line did not parse
  std::string path;
  int status = 0;
  std::string content_type;
  std::string content_encoding;
  std::string body;
};

// The HTTP JSON API of server/README.md, translated to the gRPC services through an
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

  // Requests handled without a socket, as one keep-alive connection would handle them:
  // `input` is the bytes a client sends (requests in a row are served in turn, up to
  // cpp-httplib's keep-alive limit). The same parser, limits, routes and error handler as
  // the connections of start(). One exchange per response.
  std::vector<HttpExchange> serve(std::string_view input);

 private:
  void add_routes();

  std::unique_ptr<v1::Jobs::Stub> jobs_;
  std::unique_ptr<v1::Results::Stub> results_;
  std::unique_ptr<grpc::health::v1::Health::Stub> health_;
  std::function<std::string()> metrics_;
  std::unique_ptr<GatewayServer> http_;
  std::size_t max_body_bytes_;
  std::thread thread_;
  int listen_fd_ = -1;  // the listening socket, once bound (its queue is resized after bind)
};

}  // namespace edwards::server
