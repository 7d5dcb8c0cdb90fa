#include "client/server_client.h"

#include <cstdio>
#include <cstdlib>

#include "proto/metadata_text.h"

namespace edwards::cli {
namespace {

ServerOptions g_options;

const char* code_name(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::UNAUTHENTICATED:
      return "UNAUTHENTICATED";
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::CANCELLED:
      return "CANCELLED";
    default:
      return "ERROR";
  }
}

}  // namespace

const ServerOptions& add_server_options(CLI::App& app) {
  app.add_option("--server", g_options.address, "edwardsd's gRPC address")->capture_default_str();
  app.add_option("--token", g_options.token, "bearer token for submit and cancel")
      ->envname("EDWARDS_TOKEN");
  return g_options;
}

std::shared_ptr<grpc::Channel> server_channel() {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);  // all taps of a long job
  return grpc::CreateCustomChannel(g_options.address, grpc::InsecureChannelCredentials(), args);
}

void authorize(grpc::ClientContext& context) {
  if (g_options.token.empty()) return;
  // gRPC aborts on metadata that is not printable ASCII, and no server token can be such.
  if (!convert::is_metadata_text(g_options.token)) {
    std::fprintf(stderr, "edwards: --token: not printable ASCII\n");
    throw CLI::RuntimeError(2);
  }
  context.AddMetadata("authorization", "Bearer " + g_options.token);
}

void fail(const grpc::ClientContext& context, const grpc::Status& status) {
  if (status.error_code() == grpc::StatusCode::UNAVAILABLE) {
    std::fprintf(stderr, "edwards: cannot reach edwardsd at %s: %s\n", g_options.address.c_str(),
                 status.error_message().c_str());
    throw CLI::RuntimeError(1);
  }
  std::string field;
  const auto& md = context.GetServerTrailingMetadata();
  if (const auto it = md.find("field"); it != md.end()) {
    field = convert::from_metadata({it->second.data(), it->second.size()});
  }
  std::fprintf(stderr, "edwards: %s: %s%s\n", code_name(status.error_code()),
               status.error_message().c_str(),
               field.empty() || status.error_message().find(field) != std::string::npos
                   ? ""
                   : (" (field " + field + ")").c_str());
  throw CLI::RuntimeError(status.error_code() == grpc::StatusCode::INVALID_ARGUMENT ? 2 : 1);
}

}  // namespace edwards::cli
