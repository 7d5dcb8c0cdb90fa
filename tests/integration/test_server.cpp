// The real edwardsd over real gRPC on loopback, with a temporary SQLite database.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "engine/experiment/tap_csv.h"
#include "engine/version.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "proto/tap_convert.h"
#include "server/store.h"
#include "server_process.h"
#include "storage/sqlite.h"
#include "tests/unit/temp_dir.h"

namespace edwards {
namespace {

using test_support::ServerProcess;
using test_support::TempDir;

constexpr int kTaps = 4;

class ServerTest : public ::testing::Test {
 protected:
  // One reference run of the small scene for the whole suite: `edwards run`, same scene.
  static void SetUpTestSuite() {
    reference_dir_ = new TempDir();
    reference_ = test_support::reference_phi(test_support::small_scene(kTaps, 1),
                                             reference_dir_->path().string());
  }
  static void TearDownTestSuite() { delete reference_dir_; }

  std::unique_ptr<ServerProcess> start(const std::vector<std::string>& args = {}) {
    return std::make_unique<ServerProcess>(dir_.file("server.sqlite"), dir_.file("server.log"),
                                           args);
  }

  static v1::Job submit_ok(v1::Jobs::Stub& jobs, const std::string& scene,
                           const std::string& request_id = "") {
    grpc::ClientContext context;
    v1::SubmitJobRequest request;
    request.set_scene_json(scene);
    request.set_request_id(request_id);
    v1::Job job;
    const grpc::Status status = jobs.SubmitJob(&context, request, &job);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return job;
  }

  static std::string trailing_field(const grpc::ClientContext& context) {
    const auto& md = context.GetServerTrailingMetadata();
    const auto it = md.find("field");
    return it == md.end() ? "" : std::string(it->second.data(), it->second.size());
  }

  TempDir dir_;
  static TempDir* reference_dir_;
  static std::vector<double> reference_;
};

TempDir* ServerTest::reference_dir_ = nullptr;
std::vector<double> ServerTest::reference_;

TEST_F(ServerTest, SubmitWatchAndGetTheTapsOfEdwardsRun) {
  const auto server = start({"--workers", "2"});
  const auto channel = server->channel();
  const auto jobs = v1::Jobs::NewStub(channel);

  {  // Health checking says SERVING.
    const auto health = grpc::health::v1::Health::NewStub(channel);
    grpc::ClientContext context;
    grpc::health::v1::HealthCheckRequest request;
    grpc::health::v1::HealthCheckResponse response;
    ASSERT_TRUE(health->Check(&context, request, &response).ok());
    EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING);
  }

  const v1::Job job = submit_ok(*jobs, test_support::small_scene(kTaps, 1));
  EXPECT_EQ(job.name(), "jobs/" + job.id());
  EXPECT_EQ(job.state(), v1::Job::QUEUED);
  EXPECT_EQ(job.taps_total(), kTaps);
  EXPECT_EQ(job.scene_name(), "server-test");
  EXPECT_EQ(job.code_version(), version_string());
  EXPECT_EQ(job.seed(), 11u);  // scenes/small/negative-g.json's

  const test_support::WatchResult watch = test_support::watch_to_end(*jobs, job.name());
  ASSERT_TRUE(watch.status.ok()) << watch.status.error_message();
  ASSERT_FALSE(watch.messages.empty());
  const v1::JobProgress& last = watch.messages.back();
  EXPECT_EQ(last.state(), v1::Job::SUCCEEDED);
  EXPECT_EQ(last.taps_done(), kTaps);
  EXPECT_EQ(last.summary().n(), kTaps);
  EXPECT_EQ(last.last_phi(), reference_.back());
  // The taps were seen one by one while the job ran, with the engine's speed.
  bool saw_running_with_speed = false;
  for (const auto& m : watch.messages) {
    if (m.state() == v1::Job::RUNNING && m.steps_per_second() > 0) saw_running_with_speed = true;
  }
  EXPECT_TRUE(saw_running_with_speed);

  // Bit-identical to `edwards run` of the same scene.
  EXPECT_EQ(test_support::stored_phi(channel, job.name()), reference_);

  // The summary is the statistics of the stored series.
  grpc::ClientContext get_context;
  v1::GetJobRequest get;
  get.set_name(job.name());
  v1::Job done;
  ASSERT_TRUE(jobs->GetJob(&get_context, get, &done).ok());
  double mean = 0;
  for (double p : reference_) mean += p / kTaps;
  EXPECT_NEAR(done.summary().mean(), mean, 1e-15);
  EXPECT_GT(done.summary().std(), 0);
  EXPECT_LT(done.summary().mean_ci95().lo(), mean);
  EXPECT_GT(done.summary().mean_ci95().hi(), mean);
  EXPECT_TRUE(done.has_start_time());
  EXPECT_TRUE(done.has_end_time());

  // Taps in pages of 3: 3, then 1, then no token.
  const auto results = v1::Results::NewStub(channel);
  std::vector<int> seen;
  std::string token;
  int pages = 0;
  do {
    grpc::ClientContext context;
    v1::ListTapsRequest request;
    request.set_parent(job.name());
    request.set_page_size(3);
    request.set_page_token(token);
    v1::ListTapsResponse response;
    ASSERT_TRUE(results->ListTaps(&context, request, &response).ok());
    for (const auto& t : response.taps()) {
      seen.push_back(t.tap());
      EXPECT_TRUE(t.has_stress());
      EXPECT_TRUE(t.has_segregation());
    }
    token = response.next_page_token();
    ++pages;
  } while (!token.empty());
  EXPECT_EQ(pages, 2);
  EXPECT_EQ(seen, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(server->terminate(), 0);
  EXPECT_NE(server->log().find("job " + job.id() + ": finished"), std::string::npos);
}

TEST_F(ServerTest, ListJobsPagesAndFilters) {
  const auto server = start({"--workers", "1"});
  const auto jobs = v1::Jobs::NewStub(server->channel());
  const std::string scene = test_support::small_scene(1, 1);
  std::vector<std::string> names;
  for (int i = 0; i < 3; ++i) {
    grpc::ClientContext context;
    v1::SubmitJobRequest request;
    request.set_scene_json(scene);
    (*request.mutable_labels())["sweep"] = i == 1 ? "b" : "a";
    v1::Job job;
    ASSERT_TRUE(jobs->SubmitJob(&context, request, &job).ok());
    names.push_back(job.name());
  }
  std::vector<std::string> listed;
  std::string token;
  int pages = 0;
  do {
    grpc::ClientContext context;
    v1::ListJobsRequest request;
    request.set_page_size(2);
    request.set_page_token(token);
    v1::ListJobsResponse response;
    ASSERT_TRUE(jobs->ListJobs(&context, request, &response).ok());
    for (const auto& j : response.jobs()) listed.push_back(j.name());
    token = response.next_page_token();
    ++pages;
  } while (!token.empty());
  EXPECT_EQ(pages, 2);
  EXPECT_EQ(listed, names);

  auto list = [&](const std::string& label, v1::Job::State state) {
    grpc::ClientContext context;
    v1::ListJobsRequest request;
    request.set_label(label);
    request.set_state(state);
    v1::ListJobsResponse response;
    EXPECT_TRUE(jobs->ListJobs(&context, request, &response).ok());
    std::vector<std::string> out;
    for (const auto& j : response.jobs()) out.push_back(j.name());
    return out;
  };
  EXPECT_EQ(list("sweep=a", v1::Job::STATE_UNSPECIFIED),
            (std::vector<std::string>{names[0], names[2]}));
  EXPECT_EQ(list("sweep=b", v1::Job::STATE_UNSPECIFIED), (std::vector<std::string>{names[1]}));
  EXPECT_EQ(list("sweep", v1::Job::STATE_UNSPECIFIED).size(), 3u);
  EXPECT_TRUE(list("other", v1::Job::STATE_UNSPECIFIED).empty());
  for (const auto& n : names) test_support::watch_to_end(*jobs, n);
  EXPECT_EQ(list("", v1::Job::SUCCEEDED).size(), 3u);
  EXPECT_TRUE(list("", v1::Job::QUEUED).empty());

  grpc::ClientContext context;
  v1::ListJobsRequest bad;
  bad.set_page_token("garbage");
  v1::ListJobsResponse response;
  EXPECT_EQ(jobs->ListJobs(&context, bad, &response).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(trailing_field(context), "page_token");
}

// Found by tests/fuzz/fuzz_http: the unknown key went into the trailing metadata `field` as it
// was, and gRPC aborts the process on metadata that is not printable ASCII. It goes
// percent-encoded now (convert::to_metadata).
TEST_F(ServerTest, AnUnknownKeyThatMetadataCannotHoldIsPercentEncoded) {
  const auto server = start({"--workers", "1"});
  const auto jobs = v1::Jobs::NewStub(server->channel());
  nlohmann::json scene = nlohmann::json::parse(test_support::small_scene(1, 1));
  scene["t\x01me_st\xc3\xa9p%"] = 1;
  grpc::ClientContext context;
  v1::SubmitJobRequest request;
  request.set_scene_json(scene.dump());
  v1::Job job;
  const grpc::Status status = jobs->SubmitJob(&context, request, &job);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(trailing_field(context), "t%01me_st%C3%A9p%25");
  EXPECT_NE(status.error_message().find("t\\x01me_st\xc3\xa9p%: unknown key"), std::string::npos)
      << status.error_message();
  grpc::ClientContext alive;
  v1::ListJobsResponse response;
  EXPECT_TRUE(jobs->ListJobs(&alive, v1::ListJobsRequest(), &response).ok()) << "edwardsd died";
}

TEST_F(ServerTest, RetriedSubmitWithTheSameRequestIdReturnsTheSameJob) {
  const auto server = start({"--workers", "1"});
  const auto jobs = v1::Jobs::NewStub(server->channel());
  const std::string scene = test_support::small_scene(1, 1);
  const v1::Job first = submit_ok(*jobs, scene, "retry-me");
  const v1::Job second = submit_ok(*jobs, scene, "retry-me");
  EXPECT_EQ(first.name(), second.name());
  EXPECT_EQ(second.request_id(), "retry-me");
  const v1::Job other = submit_ok(*jobs, scene, "another");
  EXPECT_NE(other.name(), first.name());
  grpc::ClientContext context;
  v1::ListJobsResponse response;
  ASSERT_TRUE(jobs->ListJobs(&context, v1::ListJobsRequest(), &response).ok());
  EXPECT_EQ(response.jobs_size(), 2);
}

TEST_F(ServerTest, BadRequestsGetSpecificStatusCodes) {
  const auto server = start({"--workers", "1", "--max-grains", "20"});
  const auto channel = server->channel();
  const auto jobs = v1::Jobs::NewStub(channel);
  auto submit = [&](const std::string& scene, std::string* field) {
    grpc::ClientContext context;
    v1::SubmitJobRequest request;
    request.set_scene_json(scene);
    v1::Job job;
    const grpc::Status status = jobs->SubmitJob(&context, request, &job);
    *field = trailing_field(context);
    return status;
  };
  nlohmann::json scene = nlohmann::json::parse(test_support::small_scene(kTaps, 1));
  scene["grains"] = {{{"count", 10}, {"sides", 10}, {"circumradius", 0.009}}};
  scene["time_step"] = -1e-5;
  std::string field;
  grpc::Status status = submit(scene.dump(), &field);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("time_step"), std::string::npos);
  EXPECT_EQ(field, "time_step");

  // A time step too long for the contacts: refused by build_world, also naming time_step.
  scene["time_step"] = 1e-2;
  status = submit(scene.dump(), &field);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(field, "time_step");

  status = submit("{not json", &field);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(field, "scene_json");

  // 30 grains against --max-grains 20.
  status = submit(test_support::small_scene(kTaps, 1), &field);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(status.error_message().find("--max-grains"), std::string::npos);

  for (const std::string name : {"jobs/999", "999"}) {
    grpc::ClientContext context;
    v1::GetJobRequest request;
    request.set_name(name);
    v1::Job job;
    EXPECT_EQ(jobs->GetJob(&context, request, &job).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    grpc::ClientContext context;
    v1::GetJobRequest request;
    request.set_name("jobs/abc");
    v1::Job job;
    EXPECT_EQ(jobs->GetJob(&context, request, &job).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(trailing_field(context), "name");
  }
  {
    grpc::ClientContext context;
    v1::CancelJobRequest request;
    request.set_name("jobs/999");
    v1::Job job;
    EXPECT_EQ(jobs->CancelJob(&context, request, &job).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    const auto results = v1::Results::NewStub(channel);
    grpc::ClientContext context;
    v1::ListTapsRequest request;
    request.set_parent("jobs/999");
    v1::ListTapsResponse response;
    EXPECT_EQ(results->ListTaps(&context, request, &response).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  {
    grpc::ClientContext context;
    v1::WatchJobRequest request;
    request.set_name("jobs/999");
    auto reader = jobs->WatchJob(&context, request);
    v1::JobProgress p;
    EXPECT_FALSE(reader->Read(&p));
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
  }
}

// More taps for a finished job: it goes back to the queue, continues from its final
// checkpoint, and its series is the one of a job that asked for the larger number from the start.
TEST_F(ServerTest, ExtendedJobGoesOnAsIfItHadAskedForMoreTapsFromTheStart) {
  const auto server = start({"--workers", "1"});
  const auto channel = server->channel();
  const auto jobs = v1::Jobs::NewStub(channel);
  auto extend = [&](const std::string& name, int taps, std::string* field = nullptr) {
    grpc::ClientContext context;
    v1::ExtendJobRequest request;
    request.set_name(name);
    request.set_taps(taps);
    v1::Job out;
    const grpc::Status status = jobs->ExtendJob(&context, request, &out);
    if (field != nullptr) *field = trailing_field(context);
    return std::make_pair(status, out);
  };
  const v1::Job job = submit_ok(*jobs, test_support::small_scene(2, 1));
  ASSERT_EQ(test_support::watch_to_end(*jobs, job.name()).messages.back().state(),
            v1::Job::SUCCEEDED);
  std::string field;
  const auto fewer = extend(job.name(), 2, &field);
  EXPECT_EQ(fewer.first.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(field, "taps");
  EXPECT_NE(fewer.first.error_message().find("not more than the run's 2 taps"), std::string::npos)
      << fewer.first.error_message();
  EXPECT_EQ(extend("jobs/999", 5).first.error_code(), grpc::StatusCode::NOT_FOUND);

  const auto extended = extend(job.name(), kTaps);
  ASSERT_TRUE(extended.first.ok()) << extended.first.error_message();
  EXPECT_EQ(extended.second.taps_total(), kTaps);
  EXPECT_EQ(nlohmann::json::parse(extended.second.scene_json())["protocol"]["taps"], kTaps);
  // Queued or running now: not SUCCEEDED, so a second extension is refused until it ends.
  const auto again = extend(job.name(), kTaps + 1);
  if (!again.first.ok()) {
    EXPECT_EQ(again.first.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  }
  ASSERT_EQ(test_support::watch_to_end(*jobs, job.name()).messages.back().state(),
            v1::Job::SUCCEEDED);
  const std::vector<double> phi = test_support::stored_phi(channel, job.name());
  const std::size_t total = again.first.ok() ? kTaps + 1 : kTaps;
  ASSERT_EQ(phi.size(), total);
  for (int i = 0; i < kTaps; ++i) EXPECT_EQ(phi[i], reference_[i]) << "tap " << i + 1;
}

TEST_F(ServerTest, CancelStopsAtATapBoundaryAndKeepsTheTaps) {
  const auto server = start({"--workers", "1"});
  const auto channel = server->channel();
  const auto jobs = v1::Jobs::NewStub(channel);
  const v1::Job job = submit_ok(*jobs, test_support::small_scene(500, 10));
  const v1::Job waiting = submit_ok(*jobs, test_support::small_scene(500, 10));
  ASSERT_TRUE(test_support::wait_for_taps(*jobs, job.name(), 1, 30));

  auto cancel = [&](const std::string& name) {
    grpc::ClientContext context;
    v1::CancelJobRequest request;
    request.set_name(name);
    v1::Job out;
    return jobs->CancelJob(&context, request, &out);
  };
  ASSERT_TRUE(cancel(job.name()).ok());
  ASSERT_TRUE(cancel(waiting.name()).ok());  // still queued: cancelled at once
  const test_support::WatchResult watch = test_support::watch_to_end(*jobs, job.name());
  ASSERT_TRUE(watch.status.ok());
  EXPECT_EQ(watch.messages.back().state(), v1::Job::CANCELLED);
  const int done = watch.messages.back().taps_done();
  EXPECT_GE(done, 1);
  EXPECT_LT(done, 500);
  const std::vector<double> phi = test_support::stored_phi(channel, job.name());
  EXPECT_EQ(static_cast<int>(phi.size()), done);
  // The same taps as an uninterrupted run of the same scene.
  for (int i = 0; i < std::min(done, kTaps); ++i) EXPECT_EQ(phi[i], reference_[i]);

  EXPECT_EQ(test_support::watch_to_end(*jobs, waiting.name()).messages.back().state(),
            v1::Job::CANCELLED);
  EXPECT_TRUE(test_support::stored_phi(channel, waiting.name()).empty());
  EXPECT_EQ(cancel(job.name()).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(server->log().find("job " + job.id() + ": cancelled after tap"), std::string::npos);
}

TEST_F(ServerTest, AFullQueueRefusesSubmits) {
  const auto server = start({"--workers", "1", "--max-queued", "1"});
  const auto jobs = v1::Jobs::NewStub(server->channel());
  const std::string scene = test_support::small_scene(500, 10);
  const v1::Job running = submit_ok(*jobs, scene);
  ASSERT_TRUE(test_support::wait_for_taps(*jobs, running.name(), 0, 5));
  // Wait until the worker has taken it, so that the queue is empty.
  for (int i = 0; i < 500; ++i) {
    grpc::ClientContext context;
    v1::GetJobRequest request;
    request.set_name(running.name());
    v1::Job j;
    ASSERT_TRUE(jobs->GetJob(&context, request, &j).ok());
    if (j.state() == v1::Job::RUNNING) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  submit_ok(*jobs, scene);
  grpc::ClientContext context;
  v1::SubmitJobRequest request;
  request.set_scene_json(scene);
  v1::Job job;
  EXPECT_EQ(jobs->SubmitJob(&context, request, &job).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  // Extending queues a job too: refused alike, and the job is left as it was.
  {
    grpc::ClientContext c;
    v1::ExtendJobRequest extend;
    extend.set_name(running.name());  // not SUCCEEDED either, but the full queue is said first
    extend.set_taps(600);
    v1::Job out;
    EXPECT_EQ(jobs->ExtendJob(&c, extend, &out).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    grpc::ClientContext g;
    v1::GetJobRequest get;
    get.set_name(running.name());
    v1::Job now;
    ASSERT_TRUE(jobs->GetJob(&g, get, &now).ok());
    EXPECT_EQ(now.taps_total(), 500);
  }
  EXPECT_EQ(server->terminate(), 0);
}

TEST_F(ServerTest, SubmitAndCancelNeedTheToken) {
  std::ofstream(dir_.file("token")) << "s3cret\n";
  const auto server = start({"--workers", "1", "--token-file", dir_.file("token")});
  const auto jobs = v1::Jobs::NewStub(server->channel());
  auto submit = [&](const std::string& authorization) {
    grpc::ClientContext context;
    if (!authorization.empty()) context.AddMetadata("authorization", authorization);
    v1::SubmitJobRequest request;
    request.set_scene_json(test_support::small_scene(1, 1));
    v1::Job job;
    return std::pair{jobs->SubmitJob(&context, request, &job), job};
  };
  EXPECT_EQ(submit("").first.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(submit("Bearer wrong").first.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(submit("s3cret").first.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  {
    // A refused request is not looked at: no field named for a bad scene.
    grpc::ClientContext context;
    v1::SubmitJobRequest request;
    request.set_scene_json("{\"grains\": 1}");
    v1::Job job;
    EXPECT_EQ(jobs->SubmitJob(&context, request, &job).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(trailing_field(context), "");
  }
  const auto [status, job] = submit("Bearer s3cret");
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(job.id(), "1");  // the refused submits stored nothing
  {
    grpc::ClientContext context;
    v1::CancelJobRequest request;
    request.set_name(job.name());
    v1::Job out;
    const grpc::Status refused = jobs->CancelJob(&context, request, &out);
    EXPECT_EQ(refused.error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(refused.error_message(), "missing authorization: Bearer TOKEN metadata");
  }
  {
    grpc::ClientContext context;  // extending changes state too
    v1::ExtendJobRequest request;
    request.set_name(job.name());
    request.set_taps(100);
    v1::Job out;
    EXPECT_EQ(jobs->ExtendJob(&context, request, &out).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
  }
  // Reading needs no token; the job was not cancelled.
  grpc::ClientContext context;
  v1::ListJobsRequest request;
  v1::ListJobsResponse out;
  ASSERT_TRUE(jobs->ListJobs(&context, request, &out).ok());
  ASSERT_EQ(out.jobs_size(), 1);
  EXPECT_NE(out.jobs(0).state(), v1::Job::CANCELLED);
  EXPECT_TRUE(test_support::wait_for_taps(*jobs, job.name(), 1, 60));
}

TEST_F(ServerTest, KilledDuringARunResumesToTheUninterruptedSeries) {
  const std::string scene = test_support::small_scene(kTaps, 1);
  std::string name;
  {
    const auto server = start({"--workers", "1"});
    const auto jobs = v1::Jobs::NewStub(server->channel());
    name = submit_ok(*jobs, scene).name();
    ASSERT_TRUE(test_support::wait_for_taps(*jobs, name, 2, 60));
    server->kill9();
  }
  const auto server = start({"--workers", "1"});
  const auto channel = server->channel();
  const auto jobs = v1::Jobs::NewStub(channel);
  const test_support::WatchResult watch = test_support::watch_to_end(*jobs, name);
  ASSERT_TRUE(watch.status.ok());
  EXPECT_EQ(watch.messages.back().state(), v1::Job::SUCCEEDED);
  EXPECT_EQ(test_support::stored_phi(channel, name), reference_);
  const std::string log = server->log();
  EXPECT_NE(log.find("was running when the server last stopped"), std::string::npos) << log;
  EXPECT_NE(log.find("resumed from tap"), std::string::npos) << log;
}

TEST_F(ServerTest, SigtermCheckpointsRunningJobsWhichResumeOnTheNextStart) {
  const std::string scene = test_support::small_scene(kTaps, 100);  // no periodic checkpoint
  std::string name;
  {
    const auto server = start({"--workers", "1"});
    const auto jobs = v1::Jobs::NewStub(server->channel());
    name = submit_ok(*jobs, scene).name();
    ASSERT_TRUE(test_support::wait_for_taps(*jobs, name, 1, 60));
    EXPECT_EQ(server->terminate(), 0);
    const std::string log = server->log();
    EXPECT_NE(log.find("received SIGTERM"), std::string::npos) << log;
    EXPECT_NE(log.find("checkpointed, queued for the next start"), std::string::npos) << log;
  }
  const auto server = start({"--workers", "1"});
  const auto channel = server->channel();
  const auto jobs = v1::Jobs::NewStub(channel);
  const test_support::WatchResult watch = test_support::watch_to_end(*jobs, name);
  EXPECT_EQ(watch.messages.back().state(), v1::Job::SUCCEEDED);
  EXPECT_EQ(test_support::stored_phi(channel, name), reference_);
  EXPECT_NE(server->log().find("resumed from tap"), std::string::npos);
}

TEST_F(ServerTest, AnalysisOfStoredTapsEqualsEdwardsAnalyze) {
  const auto server = start({"--workers", "2"});
  const auto channel = server->channel();
  const auto jobs = v1::Jobs::NewStub(channel);
  constexpr int kAnalysisTaps = 60;  // analyze needs 50
  nlohmann::json strong = nlohmann::json::parse(test_support::small_scene(kAnalysisTaps, 100));
  nlohmann::json weak = strong;
  weak["protocol"]["pulse_accel"] = 12;
  // The strong scene measured higher up, in a square half above the pile: a phi far below.
  nlohmann::json apart = strong;
  apart["measure"]["test_volume"]["y"] = 0.045;
  const v1::Job a = submit_ok(*jobs, strong.dump());
  const v1::Job b = submit_ok(*jobs, weak.dump());
  const v1::Job far = submit_ok(*jobs, apart.dump());
  for (const auto& j : {a, b, far}) {
    ASSERT_EQ(test_support::watch_to_end(*jobs, j.name()).messages.back().state(),
              v1::Job::SUCCEEDED);
  }

  const auto results = v1::Results::NewStub(channel);
  grpc::ClientContext context;
  v1::GetAnalysisRequest request;
  request.add_jobs(a.name());
  request.add_jobs(b.id());  // a bare id names the same job
  request.set_reference(a.name());
  request.set_bootstrap(50);
  v1::Analysis analysis;
  const grpc::Status status = results->GetAnalysis(&context, request, &analysis);
  ASSERT_TRUE(status.ok()) << status.error_message();
  nlohmann::json served = nlohmann::json::parse(analysis.json());
  {  // Asked again: the same document, from the cache.
    grpc::ClientContext again_context;
    v1::Analysis again;
    ASSERT_TRUE(results->GetAnalysis(&again_context, request, &again).ok());
    EXPECT_EQ(again.json(), analysis.json());
    EXPECT_EQ(again.SerializeAsString(), analysis.SerializeAsString());  // fields too
    sqlite::Database db(dir_.file("server.sqlite"), SQLITE_OPEN_READONLY);
    sqlite::Statement count = db.prepare("SELECT count(*) FROM analysis_cache");
    ASSERT_TRUE(count.step());
    EXPECT_EQ(count.column_int64(0), 1);
  }

  // The same series through `edwards analyze`, with V_g from the same test square.
  std::string series_args;
  for (const auto& j : {a, b}) {
    grpc::ClientContext c;
    v1::ListTapsRequest r;
    r.set_parent(j.name());
    v1::ListTapsResponse taps;
    ASSERT_TRUE(results->ListTaps(&c, r, &taps).ok());
    ASSERT_EQ(taps.taps_size(), kAnalysisTaps);
    const std::string csv = dir_.file("job" + j.id() + ".csv");
    TapCsvWriter writer(csv, false);
    for (const v1::Tap& t : taps.taps()) writer.on_tap(convert::to_record(t));
    writer.close();
    // The server labels each job by its scene's protocol.
    series_args += " --series " + j.name() + "=" + csv + " --protocol " + j.name() + "=negative_g";
  }
  char test_area[64];
  std::snprintf(test_area, sizeof(test_area), "%.17g", 0.05 * 0.05);
  const std::string out = dir_.file("analyze.json");
  const std::string command = std::string(EDWARDS_BIN_DIR "/edwards analyze") + series_args +
                              " --reference " + a.name() + " --test-area " + test_area +
                              " --bootstrap 50 --json > " + out + " 2>/dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0);
  nlohmann::json local = nlohmann::json::parse(std::ifstream(out));
  for (nlohmann::json* doc : {&served, &local}) {
    for (auto& s : (*doc)["series"]) s.erase("path");  // file path vs job name
  }
  EXPECT_EQ(served, local);
  EXPECT_EQ(served["series"][0]["protocol"], "negative_g");
  EXPECT_TRUE(served.contains("protocol_independence"));
  EXPECT_TRUE(served["series"][1].contains("beta_rel")) << served.dump(2).substr(0, 2000);
  // The structured fields repeat the document's main numbers.
  EXPECT_EQ(analysis.reference(), a.name());
  ASSERT_EQ(analysis.series_size(), 2);
  EXPECT_EQ(analysis.series(1).name(), b.name());
  EXPECT_EQ(analysis.series(1).n(), kAnalysisTaps);
  EXPECT_EQ(analysis.series(1).phi_mean(), served["series"][1]["phi_mean"].get<double>());
  ASSERT_TRUE(analysis.series(1).has_beta_rel());
  EXPECT_EQ(analysis.series(1).beta_rel(), served["series"][1]["beta_rel"].get<double>());
  EXPECT_EQ(analysis.series(1).phi_std(), served["series"][1]["phi_std"].get<double>());
  EXPECT_EQ(analysis.series(1).beta_rel_stderr(),
            served["series"][1]["beta_rel_stderr"].get<double>());
  EXPECT_EQ(analysis.series(0).beta_rel(), 0.0);  // the reference
  EXPECT_EQ(analysis.grain_area(), served["grain_area"].get<double>());
  ASSERT_EQ(analysis.has_ideal_quadron(), served["ideal_quadron"].is_object());
  if (analysis.has_ideal_quadron()) {
    EXPECT_EQ(analysis.ideal_quadron().nz_over_vg(),
              served["ideal_quadron"]["nz_over_vg"].get<double>());
  }

  grpc::ClientContext bad_context;
  v1::GetAnalysisRequest bad;
  bad.add_jobs(a.name());
  bad.set_reference(b.name());
  EXPECT_EQ(results->GetAnalysis(&bad_context, bad, &analysis).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(trailing_field(bad_context), "reference");

  grpc::ClientContext twice_context;
  v1::GetAnalysisRequest twice;
  twice.add_jobs(a.name());
  twice.add_jobs(a.id());  // the same job twice: refused by the analysis itself
  twice.set_reference(a.name());
  const grpc::Status refused = results->GetAnalysis(&twice_context, twice, &analysis);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(trailing_field(twice_context), "jobs");
  EXPECT_EQ(refused.error_message(), "jobs: the name 'jobs/" + a.id() + "' is given twice");

  // Series that do not overlap: the request is fine, the data do not allow it.
  grpc::ClientContext apart_context;
  v1::GetAnalysisRequest not_comparable;
  not_comparable.add_jobs(a.name());
  not_comparable.add_jobs(far.name());
  not_comparable.set_reference(a.name());
  not_comparable.set_bootstrap(20);
  const grpc::Status no_overlap = results->GetAnalysis(&apart_context, not_comparable, &analysis);
  EXPECT_EQ(no_overlap.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(no_overlap.error_message().find("'" + far.name() + "'"), std::string::npos)
      << no_overlap.error_message();
  EXPECT_NE(no_overlap.error_message().find("does not overlap"), std::string::npos)
      << no_overlap.error_message();
}

// A job whose test square is empty (above the pile) measures phi = 0 at every tap. GetAnalysis
// treats its series as `edwards analyze` does: reported with the tap that is not a volume
// fraction, the other jobs analysed; as the reference, the request cannot be answered.
TEST_F(ServerTest, AnalysisReportsASeriesWithPhiZeroAndAnalysesTheOthers) {
  const auto server = start({"--workers", "2"});
  const auto channel = server->channel();
  const auto jobs = v1::Jobs::NewStub(channel);
  constexpr int kAnalysisTaps = 60;
  const nlohmann::json pile = nlohmann::json::parse(test_support::small_scene(kAnalysisTaps, 100));
  nlohmann::json above = pile;
  above["measure"]["test_volume"]["y"] = 0.3;  // the pile is about 0.06 high
  const v1::Job a = submit_ok(*jobs, pile.dump());
  const v1::Job empty = submit_ok(*jobs, above.dump());
  for (const auto& j : {a, empty}) {
    ASSERT_EQ(test_support::watch_to_end(*jobs, j.name()).messages.back().state(),
              v1::Job::SUCCEEDED);
  }
  ASSERT_EQ(test_support::stored_phi(channel, empty.name()).front(), 0.0);

  const auto results = v1::Results::NewStub(channel);
  auto analyse = [&](const std::string& reference, v1::Analysis& analysis) {
    grpc::ClientContext context;
    v1::GetAnalysisRequest request;
    request.add_jobs(a.name());
    request.add_jobs(empty.name());
    request.set_reference(reference);
    request.set_bootstrap(20);
    return results->GetAnalysis(&context, request, &analysis);
  };
  v1::Analysis analysis;
  const grpc::Status status = analyse(a.name(), analysis);
  ASSERT_TRUE(status.ok()) << status.error_code() << " " << status.error_message();
  ASSERT_EQ(analysis.series_size(), 2);
  EXPECT_TRUE(analysis.series(0).error().empty()) << analysis.series(0).error();
  EXPECT_TRUE(analysis.series(0).has_phi_mean());
  EXPECT_EQ(analysis.series(0).beta_rel(), 0.0);
  const std::string& why = analysis.series(1).error();
  EXPECT_NE(why.find(empty.name()), std::string::npos) << why;
  EXPECT_NE(why.find("tap 1: 0 is not positive"), std::string::npos) << why;
  EXPECT_FALSE(analysis.series(1).has_phi_mean());
  EXPECT_FALSE(analysis.series(1).has_beta_rel());
  const nlohmann::json served = nlohmann::json::parse(analysis.json());
  EXPECT_EQ(served["series"][1]["error"], why);
  EXPECT_FALSE(served.contains("error"));

  // The same series as files: `edwards analyze` reports the zero and analyses the pile.
  std::string series_args;
  for (const auto& j : {a, empty}) {
    grpc::ClientContext c;
    v1::ListTapsRequest r;
    r.set_parent(j.name());
    v1::ListTapsResponse taps;
    ASSERT_TRUE(results->ListTaps(&c, r, &taps).ok());
    const std::string csv = dir_.file("job" + j.id() + ".csv");
    TapCsvWriter writer(csv, false);
    for (const v1::Tap& t : taps.taps()) writer.on_tap(convert::to_record(t));
    writer.close();
    series_args += " --series " + j.name() + "=" + csv;
  }
  const std::string out = dir_.file("analyze.json");
  const std::string command = std::string(EDWARDS_BIN_DIR "/edwards analyze") + series_args +
                              " --reference " + a.name() + " --test-area 0.0025 --bootstrap 20" +
                              " --json > " + out + " 2>/dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0);
  const nlohmann::json local = nlohmann::json::parse(std::ifstream(out));
  EXPECT_NE(local["series"][1]["error"].get<std::string>().find("0 is not positive"),
            std::string::npos);
  EXPECT_EQ(local["series"][0]["phi_mean"], served["series"][0]["phi_mean"]);

  // With the empty square as the reference nothing can be compared: the data's fault.
  grpc::ClientContext context;
  const grpc::Status refused = analyse(empty.name(), analysis);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(refused.error_message().find("tap 1: 0 is not positive"), std::string::npos)
      << refused.error_message();
}

// A database of the schema before scene facts: the migration fills them, and GetAnalysis reads
// them (protocol label, V_g from the reference's test square) without the scene; a job whose
// scene this edwardsd cannot parse is FAILED_PRECONDITION, named.
TEST_F(ServerTest, AnalysisOfJobsMigratedFromVersion5UsesTheirStoredSceneFacts) {
  const std::string path = dir_.file("server.sqlite");
  const nlohmann::json scene = nlohmann::json::parse(test_support::small_scene(60, 100));
  std::int64_t ok = 0, unreadable = 0;
  {
    server::Store store(path);
    server::ImportedJob job;
    job.job = server::NewJob{"server-test", scene.dump(), "", 0, {}, 60, "old", 1, {}};
    std::mt19937 random(7);
    std::normal_distribution<double> phi(0.82, 0.003);
    for (std::int32_t t = 1; t <= 60; ++t) {
      TapRecord r;
      r.tap = t;
      r.phi = phi(random);
      r.at_rest = true;
      job.taps.push_back(r);
    }
    ok = store.import_job(job).first.id;
    job.job.scene_json = R"({"name": "older"})";
    job.job.request_id = "older";
    unreadable = store.import_job(job).first.id;
    sqlite::Database db(path, SQLITE_OPEN_READWRITE);
    db.exec(
        "ALTER TABLE jobs DROP COLUMN protocol; ALTER TABLE jobs DROP COLUMN test_area; ALTER "
        "TABLE jobs DROP COLUMN grains; PRAGMA user_version = 5;");
  }
  const auto server = start({"--workers", "1"});
  const auto results = v1::Results::NewStub(server->channel());
  auto analyse = [&](std::int64_t id, v1::Analysis& analysis) {
    grpc::ClientContext context;
    v1::GetAnalysisRequest request;
    request.add_jobs(std::to_string(id));
    request.set_reference(std::to_string(id));
    request.set_bootstrap(10);
    return results->GetAnalysis(&context, request, &analysis);
  };
  v1::Analysis analysis;
  const grpc::Status status = analyse(ok, analysis);
  ASSERT_TRUE(status.ok()) << status.error_message();
  const nlohmann::json served = nlohmann::json::parse(analysis.json());
  EXPECT_EQ(served["test_area"], 0.05 * 0.05);  // small_scene's test square
  EXPECT_EQ(served["series"][0]["protocol"], "negative_g");
  const grpc::Status refused = analyse(unreadable, analysis);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(refused.error_message(),
            "jobs/" + std::to_string(unreadable) +
                " was stored with a scene this edwardsd cannot read, so its protocol and test "
                "square are unknown");
}

// GetAnalysis refusals say whose fault they are: the request's (INVALID_ARGUMENT naming the
// field, NOT_FOUND) or the data's (FAILED_PRECONDITION naming the job: too few taps yet).
TEST_F(ServerTest, AnalysisRefusalsTellTheRequestFromTheData) {
  const auto server = start({"--workers", "1"});
  const auto channel = server->channel();
  const auto jobs = v1::Jobs::NewStub(channel);
  const v1::Job job = submit_ok(*jobs, test_support::small_scene(2, 1));
  ASSERT_EQ(test_support::watch_to_end(*jobs, job.name()).messages.back().state(),
            v1::Job::SUCCEEDED);
  const auto results = v1::Results::NewStub(channel);
  auto analyse = [&](const std::function<void(v1::GetAnalysisRequest&)>& change,
                     std::string* field = nullptr) {
    grpc::ClientContext context;
    v1::GetAnalysisRequest request;
    request.add_jobs(job.name());
    request.set_reference(job.name());
    change(request);
    v1::Analysis analysis;
    const grpc::Status status = results->GetAnalysis(&context, request, &analysis);
    if (field != nullptr) *field = trailing_field(context);
    return status;
  };
  const grpc::Status not_ready = analyse([](v1::GetAnalysisRequest&) {});
  EXPECT_EQ(not_ready.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(not_ready.error_message().find("'" + job.name() + "'"), std::string::npos)
      << not_ready.error_message();
  EXPECT_NE(not_ready.error_message().find("at least 50"), std::string::npos)
      << not_ready.error_message();
  const std::vector<std::pair<std::string, std::function<void(v1::GetAnalysisRequest&)>>> bad = {
      {"discard", [](v1::GetAnalysisRequest& r) { r.set_discard(-1); }},
      {"discard",
       [](v1::GetAnalysisRequest& r) {
         r.set_discard(5);  // and the transient rule: one or the other
         r.set_discard_transient(true);
       }},
      {"method", [](v1::GetAnalysisRequest& r) { r.set_method("simplex"); }},
      {"bootstrap", [](v1::GetAnalysisRequest& r) { r.set_bootstrap(1001); }},
      {"reference", [](v1::GetAnalysisRequest& r) { r.set_reference("jobs/x"); }},
      {"jobs",
       [&](v1::GetAnalysisRequest& r) {
         for (int k = 0; k < 200; ++k) r.add_jobs(job.name());  // 201 in all
       }},
  };
  for (const auto& [name, change] : bad) {
    std::string field;
    EXPECT_EQ(analyse(change, &field).error_code(), grpc::StatusCode::INVALID_ARGUMENT) << name;
    EXPECT_EQ(field, name);
  }
  const grpc::Status unknown = analyse([](v1::GetAnalysisRequest& r) {
    r.set_jobs(0, "jobs/999");
    r.set_reference("jobs/999");
  });
  EXPECT_EQ(unknown.error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(ServerTest, KilledAtRandomMomentsResumesToTheUninterruptedSeries) {
  // Five kill -9s, each after the job has made progress and then a random delay (fixed seed:
  // a failure repeats), so that kills land in steps, in tap commits and in checkpoint
  // writes; the series must still be the one of an uninterrupted run.
  constexpr int kLongTaps = 12;
  const std::string scene = test_support::small_scene(kLongTaps, 1);
  const std::vector<double> reference = test_support::reference_phi(scene, dir_.path().string());
  std::mt19937 random(20261213);
  std::uniform_int_distribution<int> delay_ms(0, 80);
  std::string name;
  for (int round = 0; round < 5; ++round) {
    const auto server = start({"--workers", "1"});
    const auto jobs = v1::Jobs::NewStub(server->channel());
    if (round == 0) name = submit_ok(*jobs, scene).name();
    ASSERT_TRUE(test_support::wait_for_taps(*jobs, name, 2 * round + 1, 60));
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(random)));
    server->kill9();
  }
  const auto server = start({"--workers", "1"});
  const auto channel = server->channel();
  const auto jobs = v1::Jobs::NewStub(channel);
  EXPECT_EQ(test_support::watch_to_end(*jobs, name).messages.back().state(), v1::Job::SUCCEEDED);
  EXPECT_EQ(test_support::stored_phi(channel, name), reference);
  // The kills hit the running job (the log holds every round's lines).
  const std::string log = server->log();
  EXPECT_NE(log.find("was running when the server last stopped"), std::string::npos) << log;
}

TEST(WorkerTest, AJobWithTapsButNoUsableCheckpointFailsInsteadOfStartingOver) {
  TempDir dir;
  const std::string db = dir.file("s.sqlite");
  std::int64_t id = 0;
  {
    server::Store store(db);
    id = store
             .insert_job(server::NewJob{"server-test",
                                        test_support::small_scene(kTaps, 3),
                                        "",
                                        0,
                                        {},
                                        kTaps,
                                        "old",
                                        11,
                                        {}})
             .first.id;
    TapRecord t;
    t.tap = 1;
    t.phi = 0.8;
    store.append_tap(id, t);
    store.save_checkpoint(id, 1, "a checkpoint of another code version");
  }
  test_support::ServerProcess server(db, dir.file("server.log"), {"--workers", "1"});
  const auto jobs = v1::Jobs::NewStub(server.channel());
  const test_support::WatchResult watch =
      test_support::watch_to_end(*jobs, "jobs/" + std::to_string(id));
  ASSERT_FALSE(watch.messages.empty());
  EXPECT_EQ(watch.messages.back().state(), v1::Job::FAILED);
  EXPECT_NE(watch.messages.back().error_message().find("not starting over"), std::string::npos)
      << watch.messages.back().error_message();
  EXPECT_EQ(test_support::stored_phi(server.channel(), "jobs/" + std::to_string(id)),
            std::vector<double>{0.8});
}

}  // namespace
}  // namespace edwards
