#include "server/grpc_service.h"

#include <google/protobuf/timestamp.pb.h>

#include <charconv>
#include <chrono>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "engine/analysis/analyze.h"
#include "engine/experiment/build_world.h"
#include "engine/experiment/run.h"
#include "engine/experiment/scene.h"
#include "engine/version.h"
#include "proto/metadata_text.h"
#include "proto/tap_convert.h"
#include "server/analysis_proto.h"
#include "server/log.h"
#include "server/status_text.h"

namespace edwards::server {
namespace {

using grpc::Status;
using grpc::StatusCode;

constexpr int kDefaultPageSize = 50;
constexpr std::size_t kMaxLabels = 64;
constexpr std::size_t kMaxRequestIdLength = 200;
// WatchJob reads the store when the writer says the job changed. It wakes at least this often
// to see a client's cancel (the sync API has no callback for it), and sends a message at least
// every heartbeat.
constexpr auto kWatchCancelCheck = std::chrono::milliseconds(200);
constexpr auto kWatchHeartbeat = std::chrono::seconds(1);

constexpr std::size_t kMaxFieldText = 256;

// The trailing metadata "field", percent-encoded: a scene's unknown key may hold any text, and
// gRPC aborts the process on metadata that is not printable ASCII. Cut like status texts.
void add_field(grpc::ServerContext* context, const std::string& field) {
  const std::string cut = field.size() <= kMaxFieldText ? field : status_text(field, kMaxFieldText);
  context->AddTrailingMetadata("field", convert::to_metadata(cut));
}

// INVALID_ARGUMENT naming the field: in the message and in trailing metadata "field".
Status invalid_argument(grpc::ServerContext* context, const std::string& field,
                        const std::string& message) {
  if (field.empty()) return {StatusCode::INVALID_ARGUMENT, status_text(message)};
  add_field(context, field);
  return {StatusCode::INVALID_ARGUMENT, status_text(field + ": " + message)};
}

std::optional<std::int64_t> parse_positive(std::string_view text) {
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value <= 0) return std::nullopt;
  return value;
}

// "jobs/{id}", or the bare id.
std::optional<std::int64_t> parse_job_name(std::string_view name) {
  constexpr std::string_view kPrefix = "jobs/";
  if (name.substr(0, kPrefix.size()) == kPrefix) name.remove_prefix(kPrefix.size());
  return parse_positive(name);
}

std::string job_name(std::int64_t id) { return "jobs/" + std::to_string(id); }

// The job named in field `field` of a request: NOT_FOUND or INVALID_ARGUMENT otherwise.
Status find_job(grpc::ServerContext* context, const Store& store, const std::string& field,
                const std::string& name, JobRecord& out) {
  const std::optional<std::int64_t> id = parse_job_name(name);
  if (!id) return invalid_argument(context, field, "'" + name + "' is not a job name (jobs/ID)");
  std::optional<JobRecord> job = store.job(*id);
  if (!job) return {StatusCode::NOT_FOUND, job_name(*id) + " not found"};
  out = std::move(*job);
  return Status::OK;
}

void set_time(std::int64_t ms, google::protobuf::Timestamp* t) {
  t->set_seconds(ms / 1000);
  t->set_nanos(static_cast<std::int32_t>(ms % 1000) * 1'000'000);
}

void to_proto(const JobSummary& s, v1::Summary* out) {
  out->set_n(s.n);
  out->set_mean(s.mean);
  out->set_std(s.std);
  out->mutable_mean_ci95()->set_lo(s.mean_lo);
  out->mutable_mean_ci95()->set_hi(s.mean_hi);
  out->mutable_std_ci95()->set_lo(s.std_lo);
  out->mutable_std_ci95()->set_hi(s.std_hi);
}

v1::Job::State to_proto(JobState s) {
  switch (s) {
    case JobState::kQueued:
      return v1::Job::QUEUED;
    case JobState::kRunning:
      return v1::Job::RUNNING;
    case JobState::kSucceeded:
      return v1::Job::SUCCEEDED;
    case JobState::kFailed:
      return v1::Job::FAILED;
    case JobState::kCancelled:
      return v1::Job::CANCELLED;
  }
  return v1::Job::STATE_UNSPECIFIED;
}

std::optional<JobState> from_proto(v1::Job::State s) {
  switch (s) {
    case v1::Job::QUEUED:
      return JobState::kQueued;
    case v1::Job::RUNNING:
      return JobState::kRunning;
    case v1::Job::SUCCEEDED:
      return JobState::kSucceeded;
    case v1::Job::FAILED:
      return JobState::kFailed;
    case v1::Job::CANCELLED:
      return JobState::kCancelled;
    default:
      return std::nullopt;
  }
}

void to_proto(const JobRecord& j, v1::Job* out) {
  out->set_name(job_name(j.id));
  out->set_id(std::to_string(j.id));
  out->set_scene_name(j.name);
  out->set_state(to_proto(j.state));
  out->set_scene_json(j.scene_json);
  out->set_request_id(j.request_id);
  out->set_priority(j.priority);
  for (const auto& [k, v] : j.labels) (*out->mutable_labels())[k] = v;
  set_time(j.created_ms, out->mutable_create_time());
  if (j.started_ms != 0) set_time(j.started_ms, out->mutable_start_time());
  if (j.finished_ms != 0) set_time(j.finished_ms, out->mutable_end_time());
  out->set_error_message(j.error_message);
  out->set_taps_total(j.taps_total);
  out->set_taps_done(j.taps_done);
  to_proto(j.summary, out->mutable_summary());
  out->set_code_version(j.code_version);
  out->set_seed(j.seed);
}

// Page tokens are the last id (or tap) of the previous page.
Status parse_page_token(grpc::ServerContext* context, const std::string& token,
                        std::int64_t& after) {
  after = 0;
  if (token.empty()) return Status::OK;
  const std::optional<std::int64_t> value = parse_positive(token);
  if (!value) return invalid_argument(context, "page_token", "not a token from this server");
  after = *value;
  return Status::OK;
}

// The options of a GetAnalysis request, which do not depend on the stored data: INVALID_ARGUMENT
// naming the field otherwise. The analysis must use every job (every_series).
Status analysis_options(grpc::ServerContext* context, const v1::GetAnalysisRequest& request,
                        const Limits& limits, analysis::AnalyzeOptions& options) {
  if (request.jobs().empty()) return invalid_argument(context, "jobs", "no jobs given");
  if (request.jobs_size() > limits.max_analysis_jobs) {
    return invalid_argument(context, "jobs",
                            "at most " + std::to_string(limits.max_analysis_jobs) + " jobs");
  }
  const std::optional<std::int64_t> reference_id = parse_job_name(request.reference());
  if (!reference_id) {
    return invalid_argument(context, "reference",
                            "'" + request.reference() + "' is not a job name (jobs/ID)");
  }
  options.reference = job_name(*reference_id);
  if (request.discard() < 0) return invalid_argument(context, "discard", "negative");
  options.discard = static_cast<std::size_t>(request.discard());
  if (request.discard_transient() && request.discard() != 0) {
    return invalid_argument(context, "discard", "give either taps to discard or discard_transient");
  }
  options.discard_transient = request.discard_transient();
  if (!request.method().empty()) {
    const auto method = analysis::parse_method(request.method());
    if (!method) return invalid_argument(context, "method", "kde or logistic");
    options.method = *method;
  }
  options.curves = request.curves();
  if (request.bootstrap() < 0) return invalid_argument(context, "bootstrap", "negative");
  if (request.bootstrap() > limits.max_bootstrap) {
    return invalid_argument(context, "bootstrap",
                            "at most " + std::to_string(limits.max_bootstrap) + " resamples");
  }
  if (request.bootstrap() > 0) options.bootstrap = static_cast<std::size_t>(request.bootstrap());
  if (request.seed() != 0) options.seed = request.seed();
  options.every_series = true;
  return Status::OK;
}

// The request's field behind an option of the analysis (AnalysisOptionError::field): the
// series are the jobs, and V_g comes from the reference's test square. Empty for the options
// the server sets itself.
std::string request_field(const std::string& option) {
  if (option == "series") return "jobs";
  if (option == "reference" || option == "test_area") return "reference";
  return "";
}

// The stored taps of every job named, with their stored scene facts (the protocol label; A_t
// for V_g from the reference): NOT_FOUND for an unknown job; INVALID_ARGUMENT for a reference
// not among them (a job named twice is the analysis's to refuse); FAILED_PRECONDITION for a job
// without facts.
Status analysis_inputs(grpc::ServerContext* context, const Store& store,
                       const v1::GetAnalysisRequest& request, analysis::AnalyzeOptions& options,
                       std::vector<analysis::SeriesInput>& inputs) {
  for (const std::string& name : request.jobs()) {
    JobRecord job;
    if (Status s = find_job(context, store, "jobs", name, job); !s.ok()) return s;
    analysis::SeriesInput in;
    in.name = in.source = job_name(job.id);
    for (const TapRecord& t : store.taps(job.id, 0, 0)) {
      in.phi.push_back(t.phi);
      if (!t.at_rest) ++in.not_at_rest;
    }
    if (!job.facts) {
      return {StatusCode::FAILED_PRECONDITION,
              in.name +
                  " was stored with a scene this edwardsd cannot read, so its protocol and "
                  "test square are unknown"};
    }
    // Labelled by protocol, so the analysis fits each protocol on its own and compares them.
    in.protocol = job.facts->protocol;
    // V_g = A_t x mean phi of the reference: A_t from the reference's test square.
    if (in.name == options.reference) options.test_area = job.facts->test_area;
    inputs.push_back(std::move(in));
  }
  if (!options.test_area) return invalid_argument(context, "reference", "not one of the jobs");
  return Status::OK;
}

}  // namespace

Status JobsService::SubmitJob(grpc::ServerContext* context, const v1::SubmitJobRequest* request,
                              v1::Job* response) {
  if (c_.stopping.load()) return {StatusCode::UNAVAILABLE, "the server is stopping"};
  if (request->request_id().size() > kMaxRequestIdLength) {
    return invalid_argument(context, "request_id", "longer than 200 characters");
  }
  // A retried submit: the job it made the first time, whatever the queue holds now.
  if (!request->request_id().empty()) {
    if (auto existing = c_.store.job_by_request_id(request->request_id())) {
      to_proto(*existing, response);
      return Status::OK;
    }
  }
  if (request->labels().size() > kMaxLabels) {
    return invalid_argument(context, "labels", "more than 64 labels");
  }
  for (const auto& [k, v] : request->labels()) {
    if (!valid_label_text(k, false) || !valid_label_text(v, true)) {
      return invalid_argument(context, "labels",
                              "'" + k + "': keys and values are up to 63 of a-z 0-9 _ -");
    }
  }
  if (request->scene_json().size() > c_.limits.max_scene_bytes) {
    return {StatusCode::RESOURCE_EXHAUSTED,
            "scene_json: " + std::to_string(request->scene_json().size()) +
                " bytes, more than the server's limit of " +
                std::to_string(c_.limits.max_scene_bytes)};
  }
  nlohmann::json source;
  try {
    source = nlohmann::json::parse(request->scene_json());
  } catch (const nlohmann::json::exception& e) {
    return invalid_argument(context, "scene_json", std::string("not JSON: ") + e.what());
  }
  NewJob job;
  job.scene_json = request->scene_json();
  job.request_id = request->request_id();
  job.priority = request->priority();
  job.labels = {request->labels().begin(), request->labels().end()};
  job.code_version = version_string();
  try {
    const Scene scene = parse_scene(source);
    if (scene.protocol.kind == ProtocolKind::kNone) {
      return invalid_argument(context, "protocol.kind",
                              "the server runs tapping scenes (negative_g or rotating_g)");
    }
    // Read here once and stored with the job: nothing later parses the scene for them.
    job.facts = scene_facts(scene);
    if (job.facts.grains > c_.limits.max_grains) {
      return {StatusCode::RESOURCE_EXHAUSTED, "grains: " + std::to_string(job.facts.grains) +
                                                  " grains, more than the server's limit of " +
                                                  std::to_string(c_.limits.max_grains) +
                                                  " (--max-grains)"};
    }
    check_scene(scene);  // what building the world would refuse; a worker builds it, once
    job.taps_total = scene.protocol.taps;
    job.name = scene.name;
    job.seed = scene.seed;
  } catch (const SceneError& e) {
    add_field(context, e.field());
    return {StatusCode::INVALID_ARGUMENT, status_text(e.what())};
  }
  std::lock_guard lock(submit_mutex_);
  if (c_.queue.full()) {
    return {StatusCode::RESOURCE_EXHAUSTED,
            "the queue is full (" + std::to_string(c_.queue.size()) + " jobs, --max-queued)"};
  }
  auto [record, inserted] = c_.store.insert_job(job);
  if (inserted) {
    c_.queue.push(record.id, record.priority);
    log_line("job " + std::to_string(record.id) + ": queued (scene " + job.name + ", " +
             std::to_string(job.taps_total) + " taps, priority " + std::to_string(record.priority) +
             ")");
  }
  to_proto(record, response);
  return Status::OK;
}

Status JobsService::GetJob(grpc::ServerContext* context, const v1::GetJobRequest* request,
                           v1::Job* response) {
  JobRecord job;
  if (Status s = find_job(context, c_.store, "name", request->name(), job); !s.ok()) return s;
  to_proto(job, response);
  return Status::OK;
}

Status JobsService::ListJobs(grpc::ServerContext* context, const v1::ListJobsRequest* request,
                             v1::ListJobsResponse* response) {
  if (request->page_size() < 0) return invalid_argument(context, "page_size", "negative");
  const int page_size = request->page_size() == 0
                            ? kDefaultPageSize
                            : std::min(request->page_size(), c_.limits.max_page_size);
  std::int64_t after = 0;
  if (Status s = parse_page_token(context, request->page_token(), after); !s.ok()) return s;
  JobFilter filter;
  if (request->state() != v1::Job::STATE_UNSPECIFIED) {
    filter.state = from_proto(request->state());
    if (!filter.state) return invalid_argument(context, "state", "unknown state");
  }
  if (!request->label().empty()) {
    const std::string& label = request->label();
    const auto eq = label.find('=');
    filter.label_key = label.substr(0, eq);
    if (eq != std::string::npos) filter.label_value = label.substr(eq + 1);
    if (!valid_label_text(filter.label_key, false) ||
        (filter.label_value && !valid_label_text(*filter.label_value, true))) {
      return invalid_argument(context, "label", "'" + label + "' is not key or key=value");
    }
  }
  // One more than asked for tells whether there is a next page.
  std::vector<JobRecord> jobs = c_.store.list_jobs(filter, after, page_size + 1);
  const bool more = static_cast<int>(jobs.size()) > page_size;
  if (more) jobs.pop_back();
  for (const JobRecord& j : jobs) to_proto(j, response->add_jobs());
  if (more) response->set_next_page_token(std::to_string(jobs.back().id));
  return Status::OK;
}

Status JobsService::CancelJob(grpc::ServerContext* context, const v1::CancelJobRequest* request,
                              v1::Job* response) {
  JobRecord job;
  if (Status s = find_job(context, c_.store, "name", request->name(), job); !s.ok()) return s;
  if (is_terminal(job.state)) {
    return {StatusCode::FAILED_PRECONDITION,
            job_name(job.id) + " has already ended (" + std::string(to_string(job.state)) + ")"};
  }
  if (c_.queue.remove(job.id)) {
    c_.store.mark_ended(job.id, JobState::kCancelled);
    log_line("job " + std::to_string(job.id) + ": cancelled while queued");
  } else {
    c_.workers.request_cancel(job.id);
    log_line("job " + std::to_string(job.id) + ": cancel requested, stops at the next tap");
  }
  to_proto(*c_.store.job(job.id), response);
  return Status::OK;
}

Status JobsService::ExtendJob(grpc::ServerContext* context, const v1::ExtendJobRequest* request,
                              v1::Job* response) {
  JobRecord job;
  if (Status s = find_job(context, c_.store, "name", request->name(), job); !s.ok()) return s;
  nlohmann::json extended;
  try {
    extended = scene_with_more_taps(nlohmann::json::parse(job.scene_json), request->taps());
  } catch (const SceneError& e) {
    return invalid_argument(context, "taps", e.what());
  } catch (const nlohmann::json::exception& e) {
    return {StatusCode::FAILED_PRECONDITION, job_name(job.id) + ": its stored scene is unreadable"};
  }
  // As SubmitJob: a full queue refuses, before anything stored changes.
  std::lock_guard lock(submit_mutex_);
  if (c_.queue.full()) {
    return {StatusCode::RESOURCE_EXHAUSTED,
            "the queue is full (" + std::to_string(c_.queue.size()) + " jobs, --max-queued)"};
  }
  if (job.state != JobState::kSucceeded ||
      !c_.store.extend_job(job.id, extended.dump(), request->taps())) {
    return {StatusCode::FAILED_PRECONDITION, job_name(job.id) + " is " +
                                                 std::string(to_string(job.state)) +
                                                 ": only a SUCCEEDED job is extended"};
  }
  c_.queue.push(job.id, job.priority);
  log_line("job " + std::to_string(job.id) + ": extended to " + std::to_string(request->taps()) +
           " taps, queued");
  to_proto(*c_.store.job(job.id), response);
  return Status::OK;
}

Status JobsService::WatchJob(grpc::ServerContext* context, const v1::WatchJobRequest* request,
                             grpc::ServerWriter<v1::JobProgress>* writer) {
  const std::optional<std::int64_t> id = parse_job_name(request->name());
  // Counted before the read: a change committed in between wakes the first wait at once.
  std::uint64_t seen_changes = id ? c_.store.change_count(*id) : 0;
  JobRecord job;
  if (Status s = find_job(context, c_.store, "name", request->name(), job); !s.ok()) return s;
  std::optional<std::pair<JobState, std::int32_t>> sent;
  auto last_write = std::chrono::steady_clock::now();
  auto last_read = last_write;
  while (true) {
    const auto now = std::chrono::steady_clock::now();
    const std::pair<JobState, std::int32_t> seen{job.state, job.taps_done};
    if (sent != seen || now - last_write >= kWatchHeartbeat) {
      v1::JobProgress p;
      p.set_name(job_name(job.id));
      p.set_state(to_proto(job.state));
      p.set_taps_done(job.taps_done);
      p.set_taps_total(job.taps_total);
      p.set_last_phi(job.summary.last_phi);
      to_proto(job.summary, p.mutable_summary());
      p.set_error_message(job.error_message);
      if (const auto live = c_.workers.progress(job.id)) {
        p.set_steps_per_second(live->steps_per_second);
        p.set_estimated_seconds_left(live->estimated_seconds_left);
      }
      if (!writer->Write(p)) return Status::OK;  // the client went away
      sent = seen;
      last_write = now;
    }
    if (is_terminal(job.state)) return Status::OK;
    if (context->IsCancelled()) return {StatusCode::CANCELLED, "the client cancelled"};
    if (c_.stopping.load()) return {StatusCode::UNAVAILABLE, "the server is stopping"};
    const std::uint64_t changes = c_.store.wait_for_change(job.id, seen_changes, kWatchCancelCheck);
    // Writes by another process (edwards merge, import) are not signalled: read each heartbeat.
    if (changes == seen_changes && std::chrono::steady_clock::now() - last_read < kWatchHeartbeat) {
      continue;
    }
    seen_changes = changes;
    last_read = std::chrono::steady_clock::now();
    std::optional<JobRecord> fresh = c_.store.job(job.id);
    if (!fresh) return {StatusCode::NOT_FOUND, job_name(job.id) + " not found"};
    job = std::move(*fresh);
  }
}

Status ResultsService::ListTaps(grpc::ServerContext* context, const v1::ListTapsRequest* request,
                                v1::ListTapsResponse* response) {
  JobRecord job;
  if (Status s = find_job(context, c_.store, "parent", request->parent(), job); !s.ok()) return s;
  if (request->page_size() < 0) return invalid_argument(context, "page_size", "negative");
  std::int64_t after = 0;
  if (Status s = parse_page_token(context, request->page_token(), after); !s.ok()) return s;
  const int page_size = std::min(request->page_size(), c_.limits.max_taps_page_size);
  std::vector<TapRecord> taps =
      c_.store.taps(job.id, static_cast<std::int32_t>(after), page_size > 0 ? page_size + 1 : 0);
  const bool more = page_size > 0 && static_cast<int>(taps.size()) > page_size;
  if (more) taps.pop_back();
  for (const TapRecord& t : taps) convert::to_proto(t, response->add_taps());
  if (more) response->set_next_page_token(std::to_string(taps.back().tap));
  return Status::OK;
}

Status ResultsService::GetAnalysis(grpc::ServerContext* context,
                                   const v1::GetAnalysisRequest* request, v1::Analysis* response) {
  analysis::AnalyzeOptions options;
  if (Status s = analysis_options(context, *request, c_.limits, options); !s.ok()) return s;
  std::vector<analysis::SeriesInput> inputs;
  if (Status s = analysis_inputs(context, c_.store, *request, options, inputs); !s.ok()) return s;
  std::int64_t taps = 0;
  for (const analysis::SeriesInput& in : inputs) taps += static_cast<std::int64_t>(in.phi.size());
  if (taps * static_cast<std::int64_t>(options.bootstrap) > c_.limits.max_bootstrap_taps) {
    return {StatusCode::RESOURCE_EXHAUSTED,
            "bootstrap: " + std::to_string(options.bootstrap) + " resamples of " +
                std::to_string(taps) + " taps in all, more than the server's limit of " +
                std::to_string(c_.limits.max_bootstrap_taps) + " resampled taps"};
  }

  // Cached by its inputs: the series as read (a job's first n taps never change, resumed or
  // not) and every option.
  nlohmann::json key = {{"reference", options.reference},
                        {"discard", options.discard},
                        {"discard_transient", options.discard_transient},
                        {"method", request->method()},
                        {"curves", options.curves},
                        {"bootstrap", options.bootstrap},
                        {"seed", options.seed},
                        {"test_area", *options.test_area},
                        {"series", nlohmann::json::array()}};
  for (const analysis::SeriesInput& in : inputs) {
    key["series"].push_back({in.name, in.phi.size(), *in.protocol});
  }
  const std::string key_text = key.dump();
  if (std::optional<std::string> cached = c_.store.cached_analysis(key_text);
      cached && response->ParseFromString(*cached)) {
    return Status::OK;
  }
  response->Clear();
  try {
    const analysis::AnalysisResult result = analysis::analyze(inputs, options);
    // Only a reference whose taps are not volume fractions gets this far unanalysed.
    if (result.error) return {StatusCode::FAILED_PRECONDITION, status_text(*result.error)};
    to_proto(result, response);
  } catch (const analysis::SeriesNotAnalysable& e) {
    // Not ready (too few taps yet) or not comparable (no overlap): the request was fine.
    return {StatusCode::FAILED_PRECONDITION, status_text(e.what())};
  } catch (const analysis::AnalysisOptionError& e) {
    const std::string field = request_field(e.field());
    if (field.empty()) {
      return {StatusCode::INTERNAL, status_text("analysis option " + e.field() + ": " + e.what())};
    }
    return invalid_argument(context, field, e.what());
  }
  c_.store.cache_analysis(key_text, response->SerializeAsString());
  return Status::OK;
}

}  // namespace edwards::server
