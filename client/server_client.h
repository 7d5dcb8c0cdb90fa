// What the subcommands that talk to edwardsd share: the address and token, the channel, and
// one way of reporting a failed call.
#pragma once

#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

namespace edwards::cli {

struct ServerOptions {
  std::string address = "127.0.0.1:50051";  // --server
  std::string token;                        // --token, else $EDWARDS_TOKEN
};

// Registers --server and --token on the top-level app; the returned options are filled when
// the command line is parsed.
const ServerOptions& add_server_options(CLI::App& app);

std::shared_ptr<grpc::Channel> server_channel();
// Adds `authorization: Bearer TOKEN` when a token was given.
void authorize(grpc::ClientContext& context);
// Prints one line ("edwards: NOT_FOUND: jobs/7 not found") and ends the command: exit 2 for
// INVALID_ARGUMENT, 1 otherwise.
[[noreturn]] void fail(const grpc::ClientContext& context, const grpc::Status& status);

}  // namespace edwards::cli
