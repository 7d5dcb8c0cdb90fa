#include "server/auth.h"

#include <fstream>
#include <stdexcept>

#include "proto/metadata_text.h"

namespace edwards::server {
namespace {

// Compares in time independent of where the strings differ, so the token cannot be guessed
// a character at a time from response times.
bool equal_constant_time(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = static_cast<unsigned char>(diff | (a[i] ^ b[i]));
  }
  return diff == 0;
}

}  // namespace

TokenAuth TokenAuth::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read token file " + path);
  std::string line;
  std::getline(in, line);
  const auto first = line.find_first_not_of(" \t\r\n");
  const auto last = line.find_last_not_of(" \t\r\n");
  if (first == std::string::npos) throw std::runtime_error("token file " + path + " is empty");
  std::string token = line.substr(first, last - first + 1);
  // Clients send it as gRPC metadata, which holds printable ASCII only.
  if (!convert::is_metadata_text(token)) {
    throw std::runtime_error("token file " + path + ": the token is not printable ASCII");
  }
  return TokenAuth(std::move(token));
}

bool TokenAuth::accepts(std::string_view authorization) const {
  if (!token_) return true;
  constexpr std::string_view kPrefix = "Bearer ";
  if (authorization.substr(0, kPrefix.size()) != kPrefix) return false;
  return equal_constant_time(authorization.substr(kPrefix.size()), *token_);
}

grpc::Status TokenAuth::check(const grpc::ServerContext& context) const {
  if (!token_) return grpc::Status::OK;
  const auto& metadata = context.client_metadata();
  const auto it = metadata.find("authorization");
  if (it == metadata.end()) {
    return {grpc::StatusCode::UNAUTHENTICATED, "missing authorization: Bearer TOKEN metadata"};
  }
  if (!accepts(std::string_view(it->second.data(), it->second.size()))) {
    return {grpc::StatusCode::UNAUTHENTICATED, "wrong token"};
  }
  return grpc::Status::OK;
}

}  // namespace edwards::server
