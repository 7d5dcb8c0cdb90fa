// The HTTP JSON gateway of the real edwardsd (server/README.md).
#include <gtest/gtest.h>
#include <httplib.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>
#include <utility>

#include "engine/version.h"
#include "server_process.h"
#include "tests/unit/temp_dir.h"

namespace edwards {
namespace {

using nlohmann::json;
using test_support::ServerProcess;
using test_support::TempDir;

constexpr int kTaps = 4;

class HttpTest : public ::testing::Test {
 protected:
  std::unique_ptr<ServerProcess> start(std::vector<std::string> args = {}) {
    args.insert(args.end(), {"--http", "127.0.0.1:0", "--workers", "1"});
    return std::make_unique<ServerProcess>(dir_.file("server.sqlite"), dir_.file("server.log"),
                                           args);
  }
  static httplib::Client client(const ServerProcess& server) {
    const std::string& a = server.http_address();
    const auto colon = a.rfind(':');
    httplib::Client c(a.substr(0, colon), std::stoi(a.substr(colon + 1)));
    c.set_read_timeout(30);
    return c;
  }
  static json body(const httplib::Result& r) { return json::parse(r->body); }

  // Polls GET /v1/jobs/{id} until the job has ended.
  static json wait_until_ended(httplib::Client& c, const std::string& id) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
      const auto r = c.Get(("/v1/jobs/" + id).c_str());
      if (r && r->status == 200) {
        const json job = body(r);
        const std::string state = job["state"];
        if (state == "SUCCEEDED" || state == "FAILED" || state == "CANCELLED") return job;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return {};
  }

  // An error document with this status, name and (when not empty) field.
  static void expect_error(const httplib::Result& r, int code, const std::string& status,
                           const std::string& field) {
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, code) << r->body;
    const json doc = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(doc.contains("error")) << r->body;
    const json& e = doc["error"];
    EXPECT_EQ(e["code"], code);
    EXPECT_EQ(e["status"], status);
    EXPECT_FALSE(e["message"].get<std::string>().empty()) << r->body;
    if (!field.empty()) {
      EXPECT_EQ(e.value("field", ""), field) << r->body;
    }
  }

  TempDir dir_;
};

TEST_F(HttpTest, SubmitGetListTapsAndAnalysisAsJson) {
  const auto server = start();
  auto c = client(*server);
  const auto health = c.Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(body(health)["status"], "SERVING");

  const std::string scene = test_support::small_scene(kTaps, 1);
  const auto submitted =
      c.Post("/v1/jobs?request_id=h1&priority=3&label=sweep%3Da", scene, "application/json");
  ASSERT_TRUE(submitted);
  ASSERT_EQ(submitted->status, 200) << submitted->body;
  const json job = body(submitted);
  const std::string id = job["id"];
  EXPECT_EQ(job["name"], "jobs/" + id);
  EXPECT_EQ(job["state"], "QUEUED");
  EXPECT_EQ(job["priority"], 3);
  EXPECT_EQ(job["labels"]["sweep"], "a");
  EXPECT_EQ(job["taps_done"], 0);  // primitive fields are printed even when 0
  EXPECT_EQ(job["error_message"], "");
  EXPECT_EQ(job["code_version"], version_string());
  EXPECT_EQ(job["seed"], "11");  // uint64: a string in protobuf's JSON mapping
  // A retried POST with the same request_id: the same job.
  EXPECT_EQ(body(c.Post("/v1/jobs?request_id=h1", scene, "application/json"))["id"], id);

  const json done = wait_until_ended(c, id);
  ASSERT_EQ(done["state"], "SUCCEEDED") << done.dump();
  EXPECT_EQ(done["taps_done"], kTaps);
  EXPECT_EQ(done["summary"]["n"], kTaps);

  const std::vector<double> reference = test_support::reference_phi(scene, dir_.path().string());
  const json taps = body(c.Get(("/v1/jobs/" + id + "/taps").c_str()));
  ASSERT_EQ(taps["taps"].size(), static_cast<std::size_t>(kTaps));
  EXPECT_EQ(taps["next_page_token"], "");
  for (int i = 0; i < kTaps; ++i) {
    EXPECT_EQ(taps["taps"][i]["tap"], i + 1);
    EXPECT_EQ(taps["taps"][i]["phi"].get<double>(), reference[i]);  // exact through JSON
  }
  const json page = body(c.Get(("/v1/jobs/" + id + "/taps?page_size=3").c_str()));
  EXPECT_EQ(page["taps"].size(), 3u);
  EXPECT_EQ(page["next_page_token"], "3");

  const auto csv = c.Get(("/v1/jobs/" + id + "/taps?format=csv").c_str());
  ASSERT_EQ(csv->status, 200);
  EXPECT_EQ(csv->body.substr(0, csv->body.find('\n')),
            "tap,phi,phi_left,phi_right,kinetic_energy,at_rest,sxx,sxy,syx,syy");
  EXPECT_EQ(std::count(csv->body.begin(), csv->body.end(), '\n'), kTaps + 1);

  const json list = body(c.Get("/v1/jobs?label=sweep%3Da&state=SUCCEEDED"));
  ASSERT_EQ(list["jobs"].size(), 1u);
  EXPECT_EQ(list["jobs"][0]["id"], id);

  const auto metrics = c.Get("/metrics");
  ASSERT_EQ(metrics->status, 200);
  EXPECT_EQ(metrics->get_header_value("Content-Type"), "text/plain; version=0.0.4");
  for (const std::string line :
       {"# TYPE edwards_jobs gauge\n", "edwards_jobs{state=\"SUCCEEDED\"} 1\n",
        "edwards_jobs{state=\"QUEUED\"} 0\n", "edwards_queue_length 0\n",
        "edwards_running_jobs 0\n", "edwards_taps_total 4\n",
        "# TYPE edwards_particle_steps_total counter\n"}) {
    EXPECT_NE(metrics->body.find(line), std::string::npos) << line << metrics->body;
  }
  // 30 grains stepped through the preparation and four taps of 0.5 s at 5e-5 s (10000 steps).
  const auto at = metrics->body.find("\nedwards_particle_steps_total ");
  ASSERT_NE(at, std::string::npos);
  const double particle_steps = std::stod(metrics->body.substr(at + 30));
  EXPECT_GE(particle_steps, 30.0 * 4 * 10000);
  EXPECT_EQ(std::fmod(particle_steps, 30.0), 0.0);

  // Four taps are too few to analyse: the job is not ready (FAILED_PRECONDITION, naming it),
  // which is not the request's fault (INVALID_ARGUMENT, naming the field). Both are 400.
  const std::string analysis = "/v1/analysis?jobs=" + id + "&reference=" + id;
  const auto not_ready = c.Get(analysis.c_str());
  expect_error(not_ready, 400, "FAILED_PRECONDITION", "");
  EXPECT_NE(body(not_ready)["error"]["message"].get<std::string>().find("'jobs/" + id + "'"),
            std::string::npos)
      << not_ready->body;
  expect_error(c.Get((analysis + "&method=simplex").c_str()), 400, "INVALID_ARGUMENT", "method");
  // discard=auto is accepted (the job is still not ready); a word that is not `auto` is not.
  expect_error(c.Get((analysis + "&discard=auto").c_str()), 400, "FAILED_PRECONDITION", "");
  expect_error(c.Get((analysis + "&discard=some").c_str()), 400, "INVALID_ARGUMENT", "discard");
  expect_error(c.Get(("/v1/analysis?jobs=" + id + "," + id + "&reference=" + id).c_str()), 400,
               "INVALID_ARGUMENT", "jobs");
}

TEST_F(HttpTest, ErrorsAreJsonWithTheStatusAndField) {
  const auto server = start({"--max-grains", "20"});
  auto c = client(*server);
  json scene = json::parse(test_support::small_scene(kTaps, 1));
  scene["grains"] = {{{"count", 10}, {"sides", 10}, {"circumradius", 0.009}}};
  scene["time_step"] = -1e-5;
  expect_error(c.Post("/v1/jobs", scene.dump(), "application/json"), 400, "INVALID_ARGUMENT",
               "time_step");
  expect_error(c.Post("/v1/jobs", "{\"name\": ", "application/json"), 400, "INVALID_ARGUMENT",
               "scene_json");
  expect_error(c.Post("/v1/jobs", "", "application/json"), 400, "INVALID_ARGUMENT", "scene_json");
  expect_error(c.Post("/v1/jobs?priority=high", scene.dump(), "application/json"), 400,
               "INVALID_ARGUMENT", "priority");
  expect_error(c.Post("/v1/jobs", test_support::small_scene(kTaps, 1), "application/json"), 429,
               "RESOURCE_EXHAUSTED", "");
  expect_error(c.Post("/v1/jobs", std::string(5 << 20, ' '), "application/json"), 413,
               "RESOURCE_EXHAUSTED", "");
  expect_error(c.Get("/v1/jobs/999"), 404, "NOT_FOUND", "");
  expect_error(c.Get("/v1/jobs/999/taps"), 404, "NOT_FOUND", "");
  expect_error(c.Post("/v1/jobs/999:cancel", "", "application/json"), 404, "NOT_FOUND", "");
  expect_error(c.Post("/v1/jobs/999:extend", R"({"taps": 10})", "application/json"), 404,
               "NOT_FOUND", "");
  expect_error(c.Post("/v1/jobs/999:extend", R"({"taps": "ten"})", "application/json"), 400,
               "INVALID_ARGUMENT", "taps");
  expect_error(c.Get("/v1/jobs?state=SLEEPING"), 400, "INVALID_ARGUMENT", "state");
  expect_error(c.Get("/v1/jobs?page_token=x"), 400, "INVALID_ARGUMENT", "page_token");
  expect_error(c.Get("/v1/nothing"), 404, "NOT_FOUND", "");
  expect_error(c.Get("/v1/analysis?jobs=999&reference=999"), 404, "NOT_FOUND", "");

  scene["time_step"] = 5e-5;
  scene["protocol"]["taps"] = 1;
  const json job = json::parse(c.Post("/v1/jobs", scene.dump(), "application/json")->body);
  const std::string id = job["id"];
  ASSERT_EQ(wait_until_ended(c, id)["state"], "SUCCEEDED");
  expect_error(c.Post(("/v1/jobs/" + id + ":cancel").c_str(), "", "application/json"), 400,
               "FAILED_PRECONDITION", "");
}

TEST_F(HttpTest, TheTokenIsTheAuthorizationHeader) {
  std::ofstream(dir_.file("token")) << "t0ken\n";
  const auto server = start({"--token-file", dir_.file("token")});
  auto c = client(*server);
  const std::string scene = test_support::small_scene(500, 10);
  EXPECT_EQ(c.Post("/v1/jobs", scene, "application/json")->status, 401);
  EXPECT_EQ(
      c.Post("/v1/jobs", {{"Authorization", "Bearer nope"}}, scene, "application/json")->status,
      401);
  const auto ok =
      c.Post("/v1/jobs", {{"Authorization", "Bearer t0ken"}}, scene, "application/json");
  ASSERT_EQ(ok->status, 200) << ok->body;
  const std::string id = json::parse(ok->body)["id"];
  EXPECT_EQ(c.Get(("/v1/jobs/" + id).c_str())->status, 200);  // reads need no token
  const std::string cancel = "/v1/jobs/" + id + ":cancel";
  EXPECT_EQ(c.Post(cancel.c_str(), "", "application/json")->status, 401);
  EXPECT_EQ(
      c.Post(cancel.c_str(), {{"Authorization", "Bearer t0ken"}}, "", "application/json")->status,
      200);
  EXPECT_EQ(wait_until_ended(c, id)["state"], "CANCELLED");
}

// Found by tests/fuzz/fuzz_http: a scene key holding a control character went into the
// trailing metadata `field`, and gRPC aborted edwardsd on that metadata; a key holding NUL cut
// the message to nothing.
TEST_F(HttpTest, ControlCharactersInAKeyAreNamedAndTheServerStaysUp) {
  const auto server = start();
  auto c = client(*server);
  json scene = json::parse(test_support::small_scene(kTaps, 1));
  scene[std::string("tme_step\x04")] = 0.01;
  const auto r = c.Post("/v1/jobs", scene.dump(), "application/json");
  ASSERT_TRUE(r) << "edwardsd died";
  expect_error(r, 400, "INVALID_ARGUMENT", std::string("tme_step\x04"));
  EXPECT_NE(json::parse(r->body)["error"]["message"].get<std::string>().find("tme_step\\x04"),
            std::string::npos)
      << r->body;
  json nul = json::parse(test_support::small_scene(kTaps, 1));
  nul[std::string("\0rotocol", 8)] = 1;
  expect_error(c.Post("/v1/jobs", nul.dump(), "application/json"), 400, "INVALID_ARGUMENT",
               std::string("\0rotocol", 8));
  const auto health = c.Get("/healthz");
  ASSERT_TRUE(health) << "edwardsd died";
  EXPECT_EQ(health->status, 200);
}

// Found by the fuzzer: protobuf refuses to send a string field that is not UTF-8, and such
// a query parameter, path or body was a 500.
TEST_F(HttpTest, TextThatIsNotUtf8IsRefusedNamingWhere) {
  const auto server = start();
  auto c = client(*server);
  expect_error(c.Get("/v1/jobs?page_token=%CD%FF"), 400, "INVALID_ARGUMENT", "page_token");
  expect_error(c.Get("/v1/jobs/%FF"), 400, "INVALID_ARGUMENT", "path");
  expect_error(c.Get("/v1/analysis?jobs=1&reference=%C0%80"), 400, "INVALID_ARGUMENT", "reference");
  expect_error(c.Post("/v1/jobs", "{\"name\": \"\xff\"}", "application/json"), 400,
               "INVALID_ARGUMENT", "scene_json");
  expect_error(
      c.Post("/v1/jobs?label=a%3D%FF", test_support::small_scene(kTaps, 1), "application/json"),
      400, "INVALID_ARGUMENT", "label");
}

// Found by the fuzzer: the header went on as gRPC metadata, on which gRPC aborts the process
// unless it is printable ASCII.
TEST_F(HttpTest, AnAuthorizationHeaderThatIsNotAsciiIsUnauthenticated) {
  std::ofstream(dir_.file("token")) << "t0ken\n";
  const auto server = start({"--token-file", dir_.file("token")});
  auto c = client(*server);
  const std::string scene = test_support::small_scene(kTaps, 1);
  expect_error(
      c.Post("/v1/jobs", {{"Authorization", "Bearer \x01t0ken\xff"}}, scene, "application/json"),
      401, "UNAUTHENTICATED", "");
  expect_error(
      c.Post("/v1/jobs/1:cancel", {{"Authorization", "Bearer \xc3\xa9"}}, "", "application/json"),
      401, "UNAUTHENTICATED", "");
  const auto health = c.Get("/healthz");
  ASSERT_TRUE(health) << "edwardsd died";
  EXPECT_EQ(health->status, 200);
}

// Found with the fuzzer's harness: cpp-httplib served Range headers, cutting JSON (errors too)
// into 206 and multipart replies, and answered an unparsable one with 416.
TEST_F(HttpTest, RangeHeadersStillGetWholeDocuments) {
  const auto server = start();
  auto c = client(*server);
  const auto list = c.Get("/v1/jobs", {{"Range", "bytes=0-5"}});
  ASSERT_TRUE(list);
  EXPECT_EQ(list->status, 200);
  EXPECT_TRUE(json::parse(list->body).contains("jobs")) << list->body;
  expect_error(c.Get("/v1/jobs/999", {{"Range", "bytes=0-5,8-9"}}), 404, "NOT_FOUND", "");
  expect_error(c.Get("/v1/jobs", {{"Range", "bytes=zz"}}), 400, "INVALID_ARGUMENT", "");
}

// Found with the fuzzer's harness: cpp-httplib 0.11 holds a body to the 4 MiB limit only when
// it has a Content-Length; a chunked or compressed one it read (and inflated) whole. Bodies are
// read through a bounded reader now, whatever their framing.
TEST_F(HttpTest, EveryBodyIsHeldToTheLimitWhateverItsFraming) {
  const auto server = start();
  auto c = client(*server);
  c.set_keep_alive(true);  // and the connection stays in step
  const std::string scene = test_support::small_scene(kTaps, 1);
  auto chunked = [&](const std::string& body) {
    std::size_t at = 0;
    return c.Post(
        "/v1/jobs",
        [&](std::size_t, httplib::DataSink& sink) {
          if (at == body.size()) {
            sink.done();
            return true;
          }
          const std::size_t n = std::min<std::size_t>(64 << 10, body.size() - at);
          at += n;
          return sink.write(body.data() + at - n, n);
        },
        "application/json");
  };
  const auto small = chunked(scene);
  ASSERT_TRUE(small);
  EXPECT_EQ(small->status, 200) << small->body;
  expect_error(chunked(std::string(5 << 20, ' ')), 413, "RESOURCE_EXHAUSTED", "");
  expect_error(c.Put("/v1/jobs", std::string(1000, ' '), "application/json"), 404, "NOT_FOUND", "");
  expect_error(c.Get("/v1/jobs/999"), 404, "NOT_FOUND", "");  // its own reply, not a stale one
  c.set_compress(true);                                       // gzip, Content-Encoding: gzip
  const auto compressed = c.Post("/v1/jobs", scene, "application/json");
  ASSERT_TRUE(compressed);
  EXPECT_EQ(compressed->status, 200) << compressed->body;
  // 5 MiB of spaces inflate from a few KiB.
  expect_error(c.Post("/v1/jobs", std::string(5 << 20, ' '), "application/json"), 413,
               "RESOURCE_EXHAUSTED", "");
}

// Found by the fuzzer: bootstrap had no upper bound, and a large one exhausted memory.
TEST_F(HttpTest, BootstrapHasAnUpperBound) {
  const auto server = start();
  auto c = client(*server);
  const auto submitted =
      c.Post("/v1/jobs", test_support::small_scene(kTaps, 1), "application/json");
  ASSERT_TRUE(submitted);
  const std::string id = json::parse(submitted->body)["id"];
  expect_error(
      c.Get(("/v1/analysis?jobs=" + id + "&reference=" + id + "&bootstrap=2000000").c_str()), 400,
      "INVALID_ARGUMENT", "bootstrap");
}

// A second edwardsd on a port in use must fail, not share it: with SO_REUSEPORT (the default of
// gRPC and of cpp-httplib) it started, and the kernel split the first server's clients between
// two databases. `timeout` bounds the case where the second server does start.
TEST_F(HttpTest, ASecondServerOnAPortInUseFailsToStartAndTheFirstServesOn) {
  const auto first = start();
  for (const auto& [grpc, http] : {std::pair{first->address(), std::string("127.0.0.1:0")},
                                   std::pair{std::string("127.0.0.1:0"), first->http_address()}}) {
    const std::string log = dir_.file("second.log");
    const std::string command = "timeout 30 " EDWARDS_BIN_DIR "/edwardsd --db " +
                                dir_.file("second.sqlite") + " --grpc " + grpc + " --http " + http +
                                " 2> " + log;
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 1) << "124: the second server started";
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string in_use = grpc == first->address() ? grpc : http;
    EXPECT_NE(text.find("cannot listen on " + in_use), std::string::npos) << text;
  }
  auto c = client(*first);
  const auto health = c.Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  std::unique_ptr<v1::Jobs::Stub> jobs = v1::Jobs::NewStub(first->channel());
  grpc::ClientContext context;
  v1::ListJobsRequest request;
  v1::ListJobsResponse response;
  EXPECT_TRUE(jobs->ListJobs(&context, request, &response).ok());
}

// cpp-httplib's compiled backlog is 5; 64 clients connecting at once then lost SYNs and waited
// out the 1 s retransmission. ss reports a listening socket's backlog in its Send-Q column.
TEST_F(HttpTest, TheHttpListenerQueuesAsManyConnectionsAsTheSystemAllows) {
  const auto server = start();
  const std::string& a = server->http_address();
  const std::string port = a.substr(a.rfind(':') + 1);
  const std::string out = dir_.file("ss.txt");
  ASSERT_EQ(std::system(("ss -Hltn 'sport = :" + port + "' > " + out).c_str()), 0);
  std::ifstream in(out);
  std::string state;
  int recv_q = -1, send_q = -1;
  in >> state >> recv_q >> send_q;
  ASSERT_EQ(state, "LISTEN");
  EXPECT_GE(send_q, 128);  // SOMAXCONN, capped by net.core.somaxconn (4096 here, 128 at least)
}

}  // namespace
}  // namespace edwards
