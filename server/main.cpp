// edwardsd: the simulation service. Jobs submitted over gRPC are queued, run by the engine
// on worker threads and stored with every tap in SQLite; see server/README.md.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <pthread.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "engine/version.h"
#include "server/auth.h"
#include "server/grpc_service.h"
#include "server/http_gateway.h"
#include "server/job_queue.h"
#include "server/log.h"
#include "server/metrics.h"
#include "server/store.h"
#include "server/worker_pool.h"

namespace {

struct Options {
  std::string db;
  std::string grpc_address = "127.0.0.1:50051";
  std::string http_address;  // empty: no HTTP gateway
  int workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string token_file;
  int max_queued = 1000;
  int max_grains = 20000;
  int worker_nice = 0;
};

int serve(const Options& o, const sigset_t& signals) {
  using edwards::server::log_line;
  edwards::server::Store store(o.db);
  for (const std::int64_t id : store.requeue_running()) {
    log_line("job " + std::to_string(id) +
             ": was running when the server last stopped, queued "
             "to resume from its last checkpoint");
  }
  edwards::server::JobQueue queue(static_cast<std::size_t>(o.max_queued));
  const auto queued = store.queued_jobs();
  for (const auto& [id, priority] : queued) queue.push_unbounded(id, priority);
  const edwards::server::TokenAuth auth = o.token_file.empty()
                                              ? edwards::server::TokenAuth()
                                              : edwards::server::TokenAuth::from_file(o.token_file);

  std::atomic<bool> stopping{false};
  edwards::server::WorkerPool workers(store, queue, o.workers, stopping, o.worker_nice);
  edwards::server::Limits limits;
  limits.max_grains = o.max_grains;
  const edwards::server::ServiceContext context{store, queue, workers, limits, stopping};
  edwards::server::JobsService jobs(context);
  edwards::server::ResultsService results(context);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(o.grpc_address, grpc::InsecureServerCredentials(), &port);
  // Without SO_REUSEPORT (gRPC's default on Linux) a second edwardsd on a port in use fails to
  // start instead of sharing the port, and so its clients, with this one.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  // Bounded request bodies: a scene and a little room for the other fields.
  builder.SetMaxReceiveMessageSize(static_cast<int>(limits.max_scene_bytes) + (64 << 10));
  builder.RegisterService(&jobs);
  builder.RegisterService(&results);
  edwards::server::add_token_check(builder, auth);
  const std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || port == 0) {
    log_line("cannot listen on " + o.grpc_address);
    queue.close();
    stopping.store(true);
    return 1;
  }
  server->GetHealthCheckService()->SetServingStatus(true);
  std::optional<edwards::server::HttpGateway> http;
  int http_port = 0;
  if (!o.http_address.empty()) {
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(-1);  // all taps of a long job in one response
    const edwards::server::Metrics metrics(store, queue, workers);
    http.emplace(server->InProcessChannel(args), limits.max_scene_bytes,
                 [metrics] { return metrics.render(); });
    try {
      http_port = http->start(o.http_address);
    } catch (const std::exception& e) {
      log_line(e.what());
      stopping.store(true);
      queue.close();
      workers.join();
      server->Shutdown();
      return 1;
    }
  }
  const std::string host = o.grpc_address.substr(0, o.grpc_address.rfind(':'));
  log_line(std::string("edwardsd ") + edwards::version_string() + ": gRPC listening on " + host +
           ":" + std::to_string(port) + ", " + std::to_string(o.workers) + " workers, database " +
           o.db + ", " + std::to_string(queued.size()) + " jobs queued" +
           (auth.enabled() ? ", token required" : ""));
  if (http) {
    log_line("HTTP listening on " + o.http_address.substr(0, o.http_address.rfind(':')) + ":" +
             std::to_string(http_port));
  }

  // SIGTERM/SIGINT: stop taking work, report NOT_SERVING, let running jobs checkpoint (they go
  // back to QUEUED), then end the RPCs and exit 0.
  std::thread signal_thread([&] {
    int signal = 0;
    sigwait(&signals, &signal);
    log_line(std::string("received ") + (signal == SIGTERM ? "SIGTERM" : "SIGINT") +
             ": stopping; running jobs checkpoint and stay queued");
    server->GetHealthCheckService()->SetServingStatus(false);
    if (http) http->stop();
    stopping.store(true);
    store.wake_all();  // WatchJob streams end now
    queue.close();
    workers.join();
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  });
  server->Wait();
  signal_thread.join();
  log_line("stopped");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Signals go to the one thread that waits for them: block them before any thread starts.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  Options o;
  CLI::App app{"edwardsd: the edwards simulation service (gRPC)"};
  app.set_version_flag("--version", edwards::version_string());
  app.add_option("--db", o.db, "SQLite database (created if missing)")->required();
  app.add_option("--grpc", o.grpc_address, "gRPC address (port 0: any free port)")
      ->capture_default_str();
  app.add_option("--http", o.http_address, "HTTP JSON address, e.g. 127.0.0.1:8080 (port 0: any)");
  app.add_option("--workers", o.workers, "jobs run at once")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--worker-nice", o.worker_nice,
                 "nice value of the worker threads (0-19): reads get the cores first")
      ->capture_default_str()
      ->check(CLI::Range(0, 19));
  app.add_option("--token-file", o.token_file,
                 "file holding the bearer token that submit and cancel need");
  app.add_option("--max-queued", o.max_queued, "queued jobs before submit is refused")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-grains", o.max_grains, "largest scene accepted, in grains")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    return serve(o, signals);
  } catch (const std::exception& e) {
    edwards::server::log_line(std::string("error: ") + e.what());
    return 1;
  }
}
