#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>

#include "edwards/v1/edwards.grpc.pb.h"
#include "server/auth.h"
#include "server/job_queue.h"
#include "server/store.h"
#include "server/worker_pool.h"

namespace edwards::server {

struct Limits {
  int max_grains = 20000;  // larger scenes: RESOURCE_EXHAUSTED
  std::size_t max_scene_bytes = 4 << 20;
  int max_page_size = 1000;         // ListJobs
  int max_taps_page_size = 100000;  // ListTaps with an explicit page_size
  // GetAnalysis: resamples per series (larger: INVALID_ARGUMENT), and resampled taps in all,
  // bootstrap x taps of every series (more: RESOURCE_EXHAUSTED); both bound its memory and time
  // (200 x 2 x 3000 taps take about 2 s).
  int max_bootstrap = 1000;
  int max_analysis_jobs = 200;  // GetAnalysis: jobs in one request (more: INVALID_ARGUMENT)
  std::int64_t max_bootstrap_taps = 20'000'000;
};

// What the services share: the store, the queue and workers, and whether the server is
// stopping (streams end then). The token check is not theirs: TokenInterceptorFactory.
struct ServiceContext {
  Store& store;
  JobQueue& queue;
  WorkerPool& workers;
  Limits limits;
  const std::atomic<bool>& stopping;
};

// edwards.v1.Jobs. Errors: INVALID_ARGUMENT names the field (in the message and in the
// trailing metadata key "field"), NOT_FOUND, FAILED_PRECONDITION, RESOURCE_EXHAUSTED,
// UNAUTHENTICATED.
class JobsService final : public edwards::v1::Jobs::Service {
 public:
  explicit JobsService(ServiceContext context) : c_(context) {}

  grpc::Status SubmitJob(grpc::ServerContext* context, const v1::SubmitJobRequest* request,
                         v1::Job* response) override;
  grpc::Status GetJob(grpc::ServerContext* context, const v1::GetJobRequest* request,
                      v1::Job* response) override;
  grpc::Status ListJobs(grpc::ServerContext* context, const v1::ListJobsRequest* request,
                        v1::ListJobsResponse* response) override;
  grpc::Status ExtendJob(grpc::ServerContext* context, const v1::ExtendJobRequest* request,
                         v1::Job* response) override;
  grpc::Status CancelJob(grpc::ServerContext* context, const v1::CancelJobRequest* request,
                         v1::Job* response) override;
  grpc::Status WatchJob(grpc::ServerContext* context, const v1::WatchJobRequest* request,
                        grpc::ServerWriter<v1::JobProgress>* writer) override;

 private:
  ServiceContext c_;
  std::mutex submit_mutex_;  // the queue-full check and the insert are one step
};

// edwards.v1.Results: the stored taps and the analysis computed from them.
class ResultsService final : public edwards::v1::Results::Service {
 public:
  explicit ResultsService(ServiceContext context) : c_(context) {}

  grpc::Status ListTaps(grpc::ServerContext* context, const v1::ListTapsRequest* request,
                        v1::ListTapsResponse* response) override;
  grpc::Status GetAnalysis(grpc::ServerContext* context, const v1::GetAnalysisRequest* request,
                           v1::Analysis* response) override;

 private:
  ServiceContext c_;
};

}  // namespace edwards::server
