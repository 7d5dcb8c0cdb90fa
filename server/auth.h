#pragma once

#include <grpcpp/grpcpp.h>

#include <optional>
#include <string>

namespace edwards::server {

// Bearer-token check for the methods that change state (submit, cancel). Without a token
// (no --token-file) everything is allowed: the server binds to loopback by default.
class TokenAuth {
 public:
  TokenAuth() = default;
  explicit TokenAuth(std::string token) : token_(std::move(token)) {}
  // The first line of FILE, surrounding whitespace removed; throws if unreadable or empty.
  static TokenAuth from_file(const std::string& path);

  bool enabled() const { return token_.has_value(); }
  // OK, or UNAUTHENTICATED for a missing or wrong `authorization: Bearer TOKEN`.
  grpc::Status check(const grpc::ServerContext& context) const;
  // The same check on the header value itself (for the HTTP gateway).
  bool accepts(std::string_view authorization) const;

 private:
  std::optional<std::string> token_;
};

}  // namespace edwards::server
