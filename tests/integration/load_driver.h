// Many clients at once against a running edwardsd, over gRPC and HTTP: the load of a group
// using one server (issue 13). Used by the integration test (test_load.cpp) and by
// bench/load_service.cpp (the figures of docs/PERFORMANCE.md, and the soak with kill -9).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "edwards/v1/edwards.grpc.pb.h"

namespace edwards::test_support {

// Where the server listens now; the soak moves it on each restart.
class Endpoint {
 public:
  void set(const std::string& grpc, const std::string& http);
  // The addresses and how many times they were set (clients reconnect when it grows).
  void get(std::string& grpc, std::string& http, int& generation) const;

 private:
  mutable std::mutex mutex_;
  std::string grpc_;
  std::string http_;
  int generation_ = 0;
};

struct LoadOptions {
  int clients = 64;      // half gRPC, half HTTP
  int requests = 10000;  // in all, watch streams and submits included
  int watchers = 8;      // of the clients: each opens WatchJob streams on the running jobs
  int submits = 8;       // new jobs (each sent twice with its request_id: one job)
  int cancels = 4;       // of the submitted jobs
  int submit_every = 0;  // a submit every this many requests; 0: spread over `requests`
  // Each client pauses between its requests, uniformly 0 to twice this (a person's page or
  // script does not ask back to back); 0: none, the server saturated.
  std::chrono::milliseconds think{20};
  std::string scene_json;  // what the submits send
  std::string request_prefix = "load";
  // Jobs to read (status, taps pages, watch) and the analysis request's jobs and reference
  // (ended jobs with enough taps, so the analysis is served).
  std::vector<std::string> read_jobs;
  std::vector<std::string> analysis_jobs;
  std::string token;  // bearer token for submit and cancel, if the server wants one
  // Soak: retry a failed request (server down) by the same request_id until this long has
  // passed since its first try; 0: no retry, every failure is an error.
  std::chrono::milliseconds retry_for{0};
  // Soak: stop after this long even before `requests` are done; 0: no limit.
  std::chrono::seconds duration{0};
};

struct LoadReport {
  std::map<std::string, int> requests;  // by kind: grpc.get_job, http.taps, ...
  int errors = 0;
  std::vector<std::string> error_samples;  // the first few: client, time, status
  std::map<int, int> errors_by_client;     // client index -> errors
  int retries = 0;                         // requests that failed once and were retried
  std::vector<double> read_ms;             // each read's latency (reads only)
  std::map<std::string, std::vector<double>> ms_by_kind;
  std::vector<std::string> submitted;  // job names made by the submits
  std::vector<std::string> cancelled;
  double seconds = 0;
  int total() const;
};

// The q-quantile (0..1) of `values` (sorted copy), 0 when empty.
double quantile(std::vector<double> values, double q);

LoadReport run_load(const Endpoint& endpoint, const LoadOptions& options);

// "name=value" of /metrics: the value of the metric (no labels), or -1 when absent or the
// request fails.
double metric(const std::string& http_address, const std::string& name);

// SubmitJob with the token (throws on an error), GetJob (throws), waiting for a job's end.
v1::Job submit(v1::Jobs::Stub& jobs, const std::string& scene, const std::string& token);
v1::Job get(v1::Jobs::Stub& jobs, const std::string& name);
// CancelJob with the token; the status (a job that has ended already is FAILED_PRECONDITION).
grpc::Status cancel(v1::Jobs::Stub& jobs, const std::string& name, const std::string& token);
bool wait_ended(v1::Jobs::Stub& jobs, const std::string& name, double seconds);
// particle-steps/s of the workers over `seconds`, from the counter of /metrics.
double steps_rate(const std::string& http_address, double seconds);

// VmRSS and VmHWM of /proc/PID/status in MiB.
double rss_mib(int pid, const char* field = "VmRSS:");

}  // namespace edwards::test_support
