// The real edwardsd as a child process on a free loopback port, and what the tests need to
// talk to it: channels, small scenes, reference runs with `edwards run`.
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>
#include <vector>

#include "edwards/v1/edwards.grpc.pb.h"

namespace edwards::test_support {

class ServerProcess {
 public:
  // Starts `edwardsd --db DB --grpc 127.0.0.1:0 ARGS...` with stderr into LOG and waits until
  // it says which port it listens on (and which HTTP port, with --http 127.0.0.1:0 in ARGS).
  // ENV: extra NAME=VALUE entries of the server's environment. Without `wait_listening`
  // the constructor returns at once (for a server expected to die before it listens).
  ServerProcess(const std::string& db, const std::string& log,
                const std::vector<std::string>& args = {}, const std::vector<std::string>& env = {},
                bool wait_listening = true);
  ~ServerProcess();  // SIGKILL if still running
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  const std::string& address() const { return address_; }
  int pid() const { return pid_; }
  // HOST:PORT of the HTTP gateway, when ARGS hold --http.
  const std::string& http_address() const { return http_address_; }
  std::shared_ptr<grpc::Channel> channel() const;
  // The whole log so far.
  std::string log() const;
  void kill9();
  // SIGTERM, then waits: the exit code (-1 if killed by a signal).
  int terminate();
  // Waits up to `seconds` for the server to end by itself: the signal that ended it, 0 for a
  // normal exit, -1 if it still runs after the wait.
  int wait_for_signal(double seconds);

 private:
  int pid_ = -1;
  std::string log_path_;
  std::string address_;
  std::string http_address_;
};

// The small tapping scene of the tests (30 grains in a 0.1 m box, Verlet at 5e-5 s, 0.5 s
// taps), as JSON text.
std::string small_scene(int taps, int checkpoint_every);

// `edwards run SCENE --out RUN.sqlite` in `dir`; returns the phi series.
std::vector<double> reference_phi(const std::string& scene_json, const std::string& dir);

// Waits (up to `seconds`) until the job has done at least `taps` taps.
bool wait_for_taps(v1::Jobs::Stub& jobs, const std::string& name, int taps, double seconds);

// WatchJob to the end: every message, and the stream's status.
struct WatchResult {
  std::vector<v1::JobProgress> messages;
  grpc::Status status;
};
WatchResult watch_to_end(v1::Jobs::Stub& jobs, const std::string& name);

// The phi of every stored tap (ListTaps, all at once).
std::vector<double> stored_phi(const std::shared_ptr<grpc::Channel>& channel,
                               const std::string& name);

}  // namespace edwards::test_support
