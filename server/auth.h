#pragma once

#include <grpcpp/grpcpp.h>
#include <grpcpp/support/server_interceptor.h>

#include <map>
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
  // OK, or UNAUTHENTICATED for a missing or wrong `authorization: Bearer TOKEN` in the
  // client's metadata.
  grpc::Status check(const std::multimap<grpc::string_ref, grpc::string_ref>& metadata) const;
  // The same check on the header value itself (for the HTTP gateway).
  bool accepts(std::string_view authorization) const;

 private:
  std::optional<std::string> token_;
};

// Whether a method needs the token: every method of the edwards services but the reads, so
// that an RPC added later is guarded until it is declared a read. Health and reflection are
// reads.
bool needs_token(std::string_view method);

// The token check of every call, in one place: a server interceptor (it sees the calls of the
// HTTP gateway's in-process channel too). gRPC 1.51's server interceptors cannot end a call
// and AuthMetadataProcessor cannot be used with insecure credentials, so a refused call goes
// on with its request cleared (every edwards RPC refuses an empty request as INVALID_ARGUMENT
// before it changes anything) and its status replaced by UNAUTHENTICATED, trailing metadata
// dropped.
// Adds the token check (TokenInterceptorFactory) to a server being built.
void add_token_check(grpc::ServerBuilder& builder, const TokenAuth& auth);

class TokenInterceptorFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit TokenInterceptorFactory(const TokenAuth& auth) : auth_(auth) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override;

 private:
  const TokenAuth& auth_;
};

}  // namespace edwards::server
