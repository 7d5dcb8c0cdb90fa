#include "server/auth.h"

#include <google/protobuf/message_lite.h>

#include <fstream>
#include <memory>
#include <stdexcept>
#include <vector>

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

grpc::Status TokenAuth::check(
    const std::multimap<grpc::string_ref, grpc::string_ref>& metadata) const {
  if (!token_) return grpc::Status::OK;
  const auto it = metadata.find("authorization");
  if (it == metadata.end()) {
    return {grpc::StatusCode::UNAUTHENTICATED, "missing authorization: Bearer TOKEN metadata"};
  }
  if (!accepts(std::string_view(it->second.data(), it->second.size()))) {
    return {grpc::StatusCode::UNAUTHENTICATED, "wrong token"};
  }
  return grpc::Status::OK;
}

bool needs_token(std::string_view method) {
  constexpr std::string_view kServices = "/edwards.v1.";
  constexpr std::string_view kReads[] = {
      "/edwards.v1.Jobs/GetJob", "/edwards.v1.Jobs/ListJobs", "/edwards.v1.Jobs/WatchJob",
      "/edwards.v1.Results/ListTaps", "/edwards.v1.Results/GetAnalysis"};
  if (method.substr(0, kServices.size()) != kServices) return false;
  for (const std::string_view read : kReads) {
    if (method == read) return false;
  }
  return true;
}

namespace {

using grpc::experimental::InterceptionHookPoints;

class TokenInterceptor final : public grpc::experimental::Interceptor {
 public:
  explicit TokenInterceptor(const TokenAuth& auth) : auth_(auth) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_INITIAL_METADATA)) {
      refused_ = auth_.check(*methods->GetRecvInitialMetadata());
    }
    if (!refused_.ok()) {
      if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_MESSAGE)) {
        if (void* request = methods->GetRecvMessage()) {
          static_cast<google::protobuf::MessageLite*>(request)->Clear();
        }
      }
      if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
        methods->GetSendTrailingMetadata()->clear();
        methods->ModifySendStatus(refused_);
      }
    }
    methods->Proceed();
  }

 private:
  const TokenAuth& auth_;
  grpc::Status refused_;
};

}  // namespace

grpc::experimental::Interceptor* TokenInterceptorFactory::CreateServerInterceptor(
    grpc::experimental::ServerRpcInfo* info) {
  if (!auth_.enabled() || !needs_token(info->method())) return nullptr;
  return new TokenInterceptor(auth_);
}

void add_token_check(grpc::ServerBuilder& builder, const TokenAuth& auth) {
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> creators;
  creators.push_back(std::make_unique<TokenInterceptorFactory>(auth));
  builder.experimental().SetInterceptorCreators(std::move(creators));
}

}  // namespace edwards::server
