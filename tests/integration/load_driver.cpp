#include "load_driver.h"

#include <grpcpp/grpcpp.h>
#include <httplib.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include "edwards/v1/edwards.grpc.pb.h"

namespace edwards::test_support {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string id_of(const std::string& name) { return name.substr(name.rfind('/') + 1); }

// The outcome of one try: ok, or why not, and whether a retry may help (server down or
// restarting).
struct Outcome {
  bool ok = true;
  bool transient = false;
  std::string error;
  std::string job_name;  // submits: the job made
};

Outcome failure(bool transient, std::string error) {
  Outcome out;
  out.ok = false;
  out.transient = transient;
  out.error = std::move(error);
  return out;
}

Outcome from_status(const grpc::Status& s, const std::string& what) {
  if (s.ok()) return {};
  const bool transient = s.error_code() == grpc::StatusCode::UNAVAILABLE ||
                         s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED ||
                         s.error_code() == grpc::StatusCode::CANCELLED;
  return failure(transient, what + ": " + std::to_string(s.error_code()) + " " + s.error_message());
}

Outcome from_http(const httplib::Result& r, const std::string& what) {
  if (!r) return failure(true, what + ": " + httplib::to_string(r.error()));
  if (r->status == 200) return {};
  return failure(r->status == 503, what + ": HTTP " + std::to_string(r->status) + " " + r->body);
}

// One client's connection: a gRPC channel or an HTTP client, remade when the endpoint moves.
class Connection {
 public:
  Connection(const Endpoint& endpoint, bool http) : endpoint_(endpoint), http_(http) {}

  void refresh() {
    std::string grpc_address, http_address;
    int generation = 0;
    endpoint_.get(grpc_address, http_address, generation);
    if (generation == generation_) return;
    generation_ = generation;
    if (http_) {
      client_ = std::make_unique<httplib::Client>("http://" + http_address);
      client_->set_keep_alive(true);
      client_->set_connection_timeout(5);
      client_->set_read_timeout(30);
    } else {
      grpc::ChannelArguments args;
      args.SetMaxReceiveMessageSize(-1);
      // Each client its own connection, as separate users would have.
      args.SetInt("grpc.use_local_subchannel_pool", 1);
      auto channel =
          grpc::CreateCustomChannel(grpc_address, grpc::InsecureChannelCredentials(), args);
      jobs_ = v1::Jobs::NewStub(channel);
      results_ = v1::Results::NewStub(channel);
    }
  }

  bool http() const { return http_; }
  httplib::Client& client() { return *client_; }
  v1::Jobs::Stub& jobs() { return *jobs_; }
  v1::Results::Stub& results() { return *results_; }

 private:
  const Endpoint& endpoint_;
  bool http_;
  int generation_ = 0;
  std::unique_ptr<httplib::Client> client_;
  std::unique_ptr<v1::Jobs::Stub> jobs_;
  std::unique_ptr<v1::Results::Stub> results_;
};

void deadline(grpc::ClientContext& c, int seconds = 30) {
  c.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(seconds));
}

class Client {
 public:
  Client(const Endpoint& endpoint, const LoadOptions& o, int index)
      : o_(o), index_(index), connection_(endpoint, index % 2 == 1), random_(index) {}

  // Runs request number `k`: its kind, whether it is a read, and how it went.
  Outcome run(int k, std::string& kind, bool& read) {
    connection_.refresh();
    const std::string& job = o_.read_jobs[static_cast<std::size_t>(k) % o_.read_jobs.size()];
    const char* side = connection_.http() ? "http." : "grpc.";
    read = true;
    if (index_ < o_.watchers * 2 && !connection_.http()) {
      read = false;
      kind = "grpc.watch";
      return watch(job);
    }
    switch (k % 20) {
      case 0:
      case 1:
      case 2:
      case 3:
      case 4:
      case 5:
        kind = std::string(side) + "get_job";
        return get_job(job);
      case 6:
      case 7:
      case 8:
      case 9:
      case 10:
        kind = std::string(side) + "taps_page";
        return taps_page(job);
      case 11:
      case 12:
      case 13:
        kind = std::string(side) + "list_jobs";
        return list_jobs(k % 2 == 0 ? "" : "load=1");
      case 14:
      case 15:
        kind = std::string(side) + "analysis";
        return analysis();
      default:
        kind = connection_.http() ? "http.metrics" : "grpc.list_running";
        return connection_.http() ? metrics() : list_running();
    }
  }

  Outcome submit(int s, std::string& kind) {
    connection_.refresh();
    const std::string request_id = o_.request_prefix + "-" + std::to_string(s);
    if (connection_.http()) {
      kind = "http.submit";
      httplib::Headers h;
      if (!o_.token.empty()) h.emplace("Authorization", "Bearer " + o_.token);
      const auto r =
          connection_.client().Post(("/v1/jobs?label=load=1&request_id=" + request_id).c_str(), h,
                                    o_.scene_json, "application/json");
      Outcome out = from_http(r, "submit " + request_id);
      if (out.ok) out.job_name = nlohmann::json::parse(r->body).at("name").get<std::string>();
      return out;
    }
    kind = "grpc.submit";
    grpc::ClientContext c;
    deadline(c);
    if (!o_.token.empty()) c.AddMetadata("authorization", "Bearer " + o_.token);
    v1::SubmitJobRequest request;
    request.set_scene_json(o_.scene_json);
    request.set_request_id(request_id);
    (*request.mutable_labels())["load"] = "1";
    v1::Job job;
    Outcome out =
        from_status(connection_.jobs().SubmitJob(&c, request, &job), "submit " + request_id);
    if (out.ok) out.job_name = job.name();
    return out;
  }

  // Cancel; `retried`: an earlier try may have cancelled it already, which is then no error.
  Outcome cancel(const std::string& name, bool retried, std::string& kind) {
    connection_.refresh();
    Outcome out;
    if (connection_.http()) {
      kind = "http.cancel";
      httplib::Headers h;
      if (!o_.token.empty()) h.emplace("Authorization", "Bearer " + o_.token);
      const auto r = connection_.client().Post(("/v1/jobs/" + id_of(name) + ":cancel").c_str(), h,
                                               "", "application/json");
      out = from_http(r, "cancel " + name);
      if (!out.ok && retried && r && r->status == 400 &&
          r->body.find("already ended (CANCELLED)") != std::string::npos) {
        out = {};
      }
      return out;
    }
    kind = "grpc.cancel";
    grpc::ClientContext c;
    deadline(c);
    if (!o_.token.empty()) c.AddMetadata("authorization", "Bearer " + o_.token);
    v1::CancelJobRequest request;
    request.set_name(name);
    v1::Job job;
    const grpc::Status s = connection_.jobs().CancelJob(&c, request, &job);
    out = from_status(s, "cancel " + name);
    if (!out.ok && retried && s.error_code() == grpc::StatusCode::FAILED_PRECONDITION &&
        s.error_message().find("already ended (CANCELLED)") != std::string::npos) {
      out = {};
    }
    return out;
  }

 private:
  Outcome get_job(const std::string& name) {
    if (connection_.http()) {
      return from_http(connection_.client().Get(("/v1/jobs/" + id_of(name)).c_str()),
                       "get " + name);
    }
    grpc::ClientContext c;
    deadline(c);
    v1::GetJobRequest request;
    request.set_name(name);
    v1::Job job;
    return from_status(connection_.jobs().GetJob(&c, request, &job), "get " + name);
  }

  Outcome taps_page(const std::string& name) {
    // A page somewhere in the series (the first 200 taps), as a page of a table or a plot
    // catching up would ask for.
    const int after = std::uniform_int_distribution<int>(0, 200)(random_);
    const std::string token = after == 0 ? "" : std::to_string(after);
    if (connection_.http()) {
      return from_http(
          connection_.client().Get(
              ("/v1/jobs/" + id_of(name) + "/taps?page_size=20&page_token=" + token).c_str()),
          "taps " + name);
    }
    grpc::ClientContext c;
    deadline(c);
    v1::ListTapsRequest request;
    request.set_parent(name);
    request.set_page_size(20);
    request.set_page_token(token);
    v1::ListTapsResponse response;
    return from_status(connection_.results().ListTaps(&c, request, &response), "taps " + name);
  }

  Outcome list_jobs(const std::string& label) {
    if (connection_.http()) {
      const std::string query = label.empty() ? "" : "&label=" + label;
      return from_http(connection_.client().Get(("/v1/jobs?page_size=50" + query).c_str()), "list");
    }
    grpc::ClientContext c;
    deadline(c);
    v1::ListJobsRequest request;
    request.set_page_size(50);
    request.set_label(label);
    v1::ListJobsResponse response;
    return from_status(connection_.jobs().ListJobs(&c, request, &response), "list");
  }

  Outcome list_running() {
    grpc::ClientContext c;
    deadline(c);
    v1::ListJobsRequest request;
    request.set_state(v1::Job::RUNNING);
    v1::ListJobsResponse response;
    return from_status(connection_.jobs().ListJobs(&c, request, &response), "list running");
  }

  Outcome analysis() {
    if (connection_.http()) {
      std::string ids;
      for (const std::string& j : o_.analysis_jobs) {
        if (!ids.empty()) ids += ',';
        ids += id_of(j);
      }
      return from_http(connection_.client().Get(("/v1/analysis?jobs=" + ids +
                                                 "&reference=" + id_of(o_.analysis_jobs.front()))
                                                    .c_str()),
                       "analysis");
    }
    grpc::ClientContext c;
    deadline(c);
    v1::GetAnalysisRequest request;
    for (const std::string& j : o_.analysis_jobs) request.add_jobs(j);
    request.set_reference(o_.analysis_jobs.front());
    v1::Analysis response;
    return from_status(connection_.results().GetAnalysis(&c, request, &response), "analysis");
  }

  Outcome metrics() { return from_http(connection_.client().Get("/metrics"), "metrics"); }

  // A watch stream: the first three messages (or the end of the job), then the client
  // cancels, as a page closed or a script interrupted would.
  Outcome watch(const std::string& name) {
    grpc::ClientContext c;
    deadline(c);
    v1::WatchJobRequest request;
    request.set_name(name);
    auto reader = connection_.jobs().WatchJob(&c, request);
    v1::JobProgress p;
    int messages = 0;
    while (messages < 3 && reader->Read(&p)) ++messages;
    if (messages == 3) c.TryCancel();
    const grpc::Status s = reader->Finish();
    if (messages == 3 && s.error_code() == grpc::StatusCode::CANCELLED) return {};
    if (messages == 0)
      return from_status(s.ok() ? grpc::Status(grpc::StatusCode::UNKNOWN, "no message") : s,
                         "watch " + name);
    return from_status(s, "watch " + name);
  }

  const LoadOptions& o_;
  int index_;
  Connection connection_;
  std::mt19937 random_;
};

}  // namespace

void Endpoint::set(const std::string& grpc, const std::string& http) {
  std::lock_guard lock(mutex_);
  grpc_ = grpc;
  http_ = http;
  ++generation_;
}

void Endpoint::get(std::string& grpc, std::string& http, int& generation) const {
  std::lock_guard lock(mutex_);
  grpc = grpc_;
  http = http_;
  generation = generation_;
}

int LoadReport::total() const {
  int n = 0;
  for (const auto& [kind, count] : requests) n += count;
  return n;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size()))) - 1;
  return values[std::min(i, values.size() - 1)];
}

LoadReport run_load(const Endpoint& endpoint, const LoadOptions& o) {
  LoadReport report;
  std::mutex report_mutex;
  std::atomic<int> next{0};
  std::atomic<int> next_submit{0};
  const auto start = Clock::now();
  // The submits are spread over the run: submit s once `s * spacing` requests were taken.
  const int spacing =
      o.submit_every > 0 ? o.submit_every : std::max(1, o.requests / std::max(1, o.submits + 1));

  auto record = [&](int client, const std::string& kind, bool read, double ms, const Outcome& out,
                    bool retried) {
    std::lock_guard lock(report_mutex);
    ++report.requests[kind];
    if (retried) ++report.retries;
    if (!out.ok) {
      ++report.errors;
      ++report.errors_by_client[client];
      if (report.error_samples.size() < 10) {
        // Which client and when: one client's burst points at its connection, a spread at
        // the server.
        std::ostringstream sample;
        sample << "client " << client << " at " << ms_since(start) / 1000.0 << " s, " << kind
               << ": " << out.error;
        report.error_samples.push_back(sample.str());
      }
      return;
    }
    if (!retried) {
      report.ms_by_kind[kind].push_back(ms);
      if (read) report.read_ms.push_back(ms);
    }
  };
  // One request with the soak's retries: the same request (same request_id) until it works
  // or retry_for passes.
  auto attempt = [&](auto&& once, bool& retried) {
    const auto first = Clock::now();
    retried = false;
    while (true) {
      Outcome out = once(retried);
      if (out.ok || !out.transient || o.retry_for.count() == 0 ||
          Clock::now() - first > o.retry_for) {
        return out;
      }
      retried = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  };

  auto out_of_time = [&] { return o.duration.count() > 0 && Clock::now() - start > o.duration; };

  std::vector<std::thread> threads;
  for (int i = 0; i < o.clients; ++i) {
    threads.emplace_back([&, i] {
      Client client(endpoint, o, i);
      std::mt19937 random(static_cast<unsigned>(1000 + i));
      std::uniform_int_distribution<int> pause(0, 2 * static_cast<int>(o.think.count()));
      while (!out_of_time()) {
        if (o.think.count() > 0)
          std::this_thread::sleep_for(std::chrono::milliseconds(pause(random)));
        const int k = next.fetch_add(1);
        if (k >= o.requests) return;
        // Submits (each twice, the second with the same request_id) and cancels, spread over
        // the run, done by whichever client takes their turn.
        if (k % spacing == spacing - 1) {
          const int s = next_submit.fetch_add(1);
          if (s < o.submits) {
            std::string kind;
            bool retried = false;
            const auto t0 = Clock::now();
            const Outcome first = attempt([&](bool) { return client.submit(s, kind); }, retried);
            record(i, kind, false, ms_since(t0), first, retried);
            if (!first.ok) continue;
            const Outcome again = attempt([&](bool) { return client.submit(s, kind); }, retried);
            Outcome same = again;
            if (again.ok && again.job_name != first.job_name) {
              same = failure(false, "resubmit made " + again.job_name + ", not " + first.job_name);
            }
            record(i, kind, false, ms_since(t0), same, retried);
            {
              std::lock_guard lock(report_mutex);
              report.submitted.push_back(first.job_name);
            }
            if (s < o.cancels) {
              const auto t1 = Clock::now();
              const Outcome c =
                  attempt([&](bool r) { return client.cancel(first.job_name, r, kind); }, retried);
              record(i, kind, false, ms_since(t1), c, retried);
              std::lock_guard lock(report_mutex);
              report.cancelled.push_back(first.job_name);
            }
            continue;
          }
        }
        std::string kind;
        bool read = false;
        bool retried = false;
        const auto t0 = Clock::now();
        const Outcome out = attempt([&](bool) { return client.run(k, kind, read); }, retried);
        record(i, kind, read, ms_since(t0), out, retried);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  report.seconds = ms_since(start) / 1000.0;
  return report;
}

v1::Job submit(v1::Jobs::Stub& jobs, const std::string& scene, const std::string& token) {
  grpc::ClientContext c;
  c.AddMetadata("authorization", "Bearer " + token);
  v1::SubmitJobRequest request;
  request.set_scene_json(scene);
  v1::Job job;
  const grpc::Status s = jobs.SubmitJob(&c, request, &job);
  if (!s.ok()) throw std::runtime_error("submit: " + s.error_message());
  return job;
}

v1::Job get(v1::Jobs::Stub& jobs, const std::string& name) {
  grpc::ClientContext c;
  v1::GetJobRequest request;
  request.set_name(name);
  v1::Job job;
  const grpc::Status s = jobs.GetJob(&c, request, &job);
  if (!s.ok()) throw std::runtime_error("get: " + s.error_message());
  return job;
}

grpc::Status cancel(v1::Jobs::Stub& jobs, const std::string& name, const std::string& token) {
  grpc::ClientContext c;
  c.AddMetadata("authorization", "Bearer " + token);
  v1::CancelJobRequest request;
  request.set_name(name);
  v1::Job job;
  return jobs.CancelJob(&c, request, &job);
}

bool wait_ended(v1::Jobs::Stub& jobs, const std::string& name, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    const v1::Job j = get(jobs, name);
    if (j.state() == v1::Job::SUCCEEDED || j.state() == v1::Job::FAILED ||
        j.state() == v1::Job::CANCELLED) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

double steps_rate(const std::string& http, double seconds) {
  const double a = test_support::metric(http, "edwards_particle_steps_total");
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const double b = test_support::metric(http, "edwards_particle_steps_total");
  return (b - a) / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double metric(const std::string& http_address, const std::string& name) {
  httplib::Client client("http://" + http_address);
  client.set_connection_timeout(5);
  const auto r = client.Get("/metrics");
  if (!r || r->status != 200) return -1;
  std::istringstream lines(r->body);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind(name + " ", 0) == 0) return std::stod(line.substr(name.size() + 1));
  }
  return -1;
}

double rss_mib(int pid, const char* field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  const std::string key = field;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) == 0) return std::stod(line.substr(key.size())) / 1024.0;  // kB
  }
  return -1;
}

}  // namespace edwards::test_support
