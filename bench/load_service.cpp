// The load of a group on one edwardsd (issue 13): CLIENTS clients, gRPC and HTTP mixed (status,
// taps pages, job lists, analysis, watch streams, a few submits and cancels), against a fresh
// edwardsd with two workers running small jobs. Prints the latencies, the workers'
// particle-steps/s before and during the load, and the server's RSS; then checks that every
// job's taps run 1..n and equal `edwards run` of its scene.
//
//   load_service [--clients 64] [--requests 10000] [--think-ms 20]
//   load_service --soak-minutes 10 [--kill-every 60]   kill -9 and restart on the same db
//
// With --soak-minutes the clients run for that long, retrying failed requests (the server down)
// by the same request_id; the jobs then run to their end on the last server.
#include <CLI/CLI.hpp>
#include <climits>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/integration/load_driver.h"
#include "tests/integration/server_process.h"

namespace {

using namespace edwards;
namespace ts = edwards::test_support;

struct Args {
  int clients = 64;
  int requests = 10000;
  int think_ms = 20;
  int worker_nice = 0;
  double soak_minutes = 0;
  int kill_every = 60;
  std::string dir;  // empty: a fresh temporary folder
};

void print_report(const ts::LoadReport& r) {
  std::printf("%d requests in %.1f s (%.0f/s), %d errors, %d retried\n", r.total(), r.seconds,
              r.total() / r.seconds, r.errors, r.retries);
  std::printf("reads: %zu, p50 %.2f ms, p99 %.2f ms, max %.2f ms\n", r.read_ms.size(),
              ts::quantile(r.read_ms, 0.5), ts::quantile(r.read_ms, 0.99),
              ts::quantile(r.read_ms, 1.0));
  std::printf("| kind | requests | p50 ms | p99 ms | max ms |\n|---|---|---|---|---|\n");
  for (const auto& [kind, ms] : r.ms_by_kind) {
    std::printf("| %s | %d | %.2f | %.2f | %.2f |\n", kind.c_str(), r.requests.at(kind),
                ts::quantile(ms, 0.5), ts::quantile(ms, 0.99), ts::quantile(ms, 1.0));
  }
  for (const std::string& e : r.error_samples) std::printf("error: %s\n", e.c_str());
}

int run(const Args& a) {
  const std::string dir = a.dir.empty() ? (std::filesystem::temp_directory_path() /
                                           ("edwards-load-" + std::to_string(::getpid())))
                                              .string()
                                        : a.dir;
  std::filesystem::create_directories(dir);
  const std::string token = "load-token";
  std::ofstream(dir + "/token") << token << "\n";
  const std::string db = dir + "/load.sqlite";
  std::vector<std::string> server_args = {"--http", "127.0.0.1:0",  "--workers",
                                          "2",      "--token-file", dir + "/token"};
  if (a.worker_nice > 0) {
    server_args.push_back("--worker-nice");
    server_args.push_back(std::to_string(a.worker_nice));
  }
  auto server = std::make_unique<ts::ServerProcess>(db, dir + "/server.log", server_args);
  std::printf("edwardsd pid %d, gRPC %s, HTTP %s, folder %s\n", server->pid(),
              server->address().c_str(), server->http_address().c_str(), dir.c_str());

  const std::string analysed = ts::small_scene(60, 20);
  // Long enough to keep both workers busy through a 10 000-request load; a soak lets them end.
  const std::string background = ts::small_scene(a.soak_minutes > 0 ? 400 : 100000, 5);
  const std::string submitted = ts::small_scene(15, 5);
  std::map<std::string, std::string> scene_of;
  {
    const auto jobs = v1::Jobs::NewStub(server->channel());
    const std::string a1 = ts::submit(*jobs, analysed, token).name();
    const std::string a2 = ts::submit(*jobs, analysed, token).name();
    if (!ts::wait_ended(*jobs, a1, 120) || !ts::wait_ended(*jobs, a2, 120)) {
      std::fprintf(stderr, "the analysis jobs did not end\n");
      return 1;
    }
    scene_of[a1] = scene_of[a2] = analysed;
    for (int i = 0; i < 2; ++i) scene_of[ts::submit(*jobs, background, token).name()] = background;
  }
  std::vector<std::string> names;
  for (const auto& [name, scene] : scene_of) names.push_back(name);
  const std::vector<std::string> analysis_jobs = {names[0], names[1]};
  const std::string b1 = names[2], b2 = names[3];
  {
    const auto jobs = v1::Jobs::NewStub(server->channel());
    ts::wait_for_taps(*jobs, b1, 3, 60);
    ts::wait_for_taps(*jobs, b2, 3, 60);
    // The analysis once before the load, as a page would have asked for it already: the load
    // reads the cached document.
    const auto results = v1::Results::NewStub(server->channel());
    grpc::ClientContext c;
    v1::GetAnalysisRequest request;
    request.add_jobs(analysis_jobs[0]);
    request.add_jobs(analysis_jobs[1]);
    request.set_reference(analysis_jobs[0]);
    v1::Analysis analysis;
    const grpc::Status status = results->GetAnalysis(&c, request, &analysis);
    if (!status.ok()) {
      std::fprintf(stderr, "GetAnalysis: %s\n", status.error_message().c_str());
      return 1;
    }
  }
  const double before = ts::steps_rate(server->http_address(), 5.0);
  std::printf("particle-steps/s before the load (5 s): %.0f; RSS %.1f MiB\n", before,
              ts::rss_mib(server->pid()));

  ts::Endpoint endpoint;
  endpoint.set(server->address(), server->http_address());
  ts::LoadOptions o;
  o.clients = a.clients;
  o.think = std::chrono::milliseconds(a.think_ms);
  o.requests = a.soak_minutes > 0 ? INT_MAX : a.requests;
  o.scene_json = submitted;
  o.read_jobs = {b1, b2, analysis_jobs[0], analysis_jobs[1]};
  o.analysis_jobs = analysis_jobs;
  o.token = token;
  if (a.soak_minutes > 0) {
    o.duration = std::chrono::seconds(static_cast<int>(a.soak_minutes * 60));
    o.retry_for = std::chrono::seconds(60);
    o.submits = INT_MAX;
    o.submit_every = 5000;
    o.cancels = 3;
  }
  // Particle-steps done under load, summed over the servers (each counts from its start).
  double steps = -ts::metric(server->http_address(), "edwards_particle_steps_total");
  double rss_max = 0;
  int kills = 0;
  const auto start = std::chrono::steady_clock::now();
  ts::LoadReport report;
  std::thread load([&] { report = ts::run_load(endpoint, o); });
  if (a.soak_minutes > 0) {
    const auto end = start + o.duration;
    auto next_kill = start + std::chrono::seconds(a.kill_every);
    while (next_kill < end) {
      std::this_thread::sleep_until(next_kill);
      const double total = ts::metric(server->http_address(), "edwards_particle_steps_total");
      if (total >= 0) steps += total;
      rss_max = std::max(rss_max, ts::rss_mib(server->pid()));
      server->kill9();
      ++kills;
      server = std::make_unique<ts::ServerProcess>(db, dir + "/server.log", server_args);
      endpoint.set(server->address(), server->http_address());
      std::printf("kill -9 number %d, restarted: pid %d (RSS before the kill %.1f MiB)\n", kills,
                  server->pid(), rss_max);
      std::fflush(stdout);
      next_kill += std::chrono::seconds(a.kill_every);
    }
  }
  load.join();
  const double total = ts::metric(server->http_address(), "edwards_particle_steps_total");
  steps += total;
  rss_max = std::max(rss_max, ts::rss_mib(server->pid()));
  const double during = steps / report.seconds;
  print_report(report);
  std::printf("particle-steps/s during the load: %.0f (%.2f of before)\n", during, during / before);
  std::printf("RSS now %.1f MiB, peak of this process %.1f MiB, largest seen %.1f MiB\n",
              ts::rss_mib(server->pid()), ts::rss_mib(server->pid(), "VmHWM:"), rss_max);
  if (kills > 0) std::printf("%d kill -9 and restarts\n", kills);

  // Every job to its end on the last server (the long ones of a plain load cancelled), then
  // each job's taps against `edwards run` of its scene.
  const auto jobs = v1::Jobs::NewStub(server->channel());
  if (a.soak_minutes == 0) {
    for (const std::string& b : {b1, b2}) ts::cancel(*jobs, b, token);
  }
  for (const std::string& s : report.submitted) scene_of[s] = submitted;
  std::map<std::string, std::vector<double>> reference;
  int faults = 0;
  int checked = 0;
  for (const auto& [name, scene] : scene_of) {
    if (!ts::wait_ended(*jobs, name, 1800)) {
      std::printf("FAULT %s did not end\n", name.c_str());
      ++faults;
      continue;
    }
    const v1::Job job = ts::get(*jobs, name);
    const std::vector<double> phi = ts::stored_phi(server->channel(), name);
    if (static_cast<int>(phi.size()) != job.taps_done()) {
      std::printf("FAULT %s: %zu taps stored, taps_done %d\n", name.c_str(), phi.size(),
                  job.taps_done());
      ++faults;
    }
    // A job cancelled after n taps against `edwards run` of its scene cut to n taps.
    std::string reference_scene = scene;
    if (job.state() != v1::Job::SUCCEEDED) {
      nlohmann::json cut = nlohmann::json::parse(scene);
      cut["protocol"]["taps"] = job.taps_done();
      reference_scene = cut.dump();
    }
    if (job.taps_done() == 0) {
      ++checked;
      continue;
    }
    auto& ref = reference[reference_scene];
    if (ref.empty()) ref = ts::reference_phi(reference_scene, dir);
    if (phi != ref) {
      std::printf("FAULT %s (%s, %zu taps): phi differs from edwards run\n", name.c_str(),
                  v1::Job::State_Name(job.state()).c_str(), phi.size());
      ++faults;
    }
    ++checked;
  }
  // Tap numbers 1..n, each once: ListTaps over HTTP would give the same; checked on the rows.
  for (const auto& [name, scene] : scene_of) {
    const auto results = v1::Results::NewStub(server->channel());
    grpc::ClientContext c;
    v1::ListTapsRequest request;
    request.set_parent(name);
    v1::ListTapsResponse taps;
    results->ListTaps(&c, request, &taps);
    for (int i = 0; i < taps.taps_size(); ++i) {
      if (taps.taps(i).tap() != i + 1) {
        std::printf("FAULT %s: tap %d at row %d\n", name.c_str(), taps.taps(i).tap(), i + 1);
        ++faults;
        break;
      }
    }
  }
  std::printf("%d jobs checked (taps 1..n, phi equal to edwards run): %d faults\n", checked,
              faults);
  server->terminate();
  if (a.dir.empty() && faults == 0 && report.errors == 0) std::filesystem::remove_all(dir);
  return faults == 0 && report.errors == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{"load_service: many clients against a fresh edwardsd (issue 13)"};
  app.add_option("--clients", a.clients, "clients at once (half gRPC, half HTTP)");
  app.add_option("--requests", a.requests, "requests in all (without --soak-minutes)");
  app.add_option("--think-ms", a.think_ms,
                 "each client's mean pause between requests (0: back to back)");
  app.add_option("--soak-minutes", a.soak_minutes, "run this long with kill -9 and restarts");
  app.add_option("--kill-every", a.kill_every, "seconds between kills in the soak");
  app.add_option("--worker-nice", a.worker_nice, "edwardsd --worker-nice");
  app.add_option("--dir", a.dir, "folder for the database and logs (kept)");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
