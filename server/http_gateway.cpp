#include "server/http_gateway.h"

#include <google/protobuf/util/json_util.h>
#include <httplib.h>
#include <sys/socket.h>

#include <charconv>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <utility>

#include "engine/experiment/tap_csv.h"
#include "proto/metadata_text.h"
#include "proto/tap_convert.h"
#include "server/string_stream.h"
#include "server/ui_assets.h"
#include "server/utf8.h"

namespace edwards::server {

// cpp-httplib's server with its one-request entry point (protected there) made callable, so
// that a request can come from any Stream, not only from a socket.
class GatewayServer : public httplib::Server {
 public:
  bool serve_one(httplib::Stream& stream, bool close_connection, bool& connection_closed) {
    return process_request(stream, close_connection, connection_closed, nullptr);
  }
  std::size_t keep_alive_max_count() const { return keep_alive_max_count_; }
};

namespace {

// Where the logger puts the responses of HttpGateway::serve (null outside serve(): the
// connections of start() are not recorded).
thread_local std::vector<HttpExchange>* t_exchanges = nullptr;

struct Recording {
  explicit Recording(std::vector<HttpExchange>& to) { t_exchanges = &to; }
  ~Recording() { t_exchanges = nullptr; }
  Recording(const Recording&) = delete;
  Recording& operator=(const Recording&) = delete;
};

constexpr const char* kJson = "application/json";

// HTTP status and canonical name of the gRPC codes the services return (others: 500).
std::pair<int, const char*> http_status(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return {200, "OK"};
    case grpc::StatusCode::INVALID_ARGUMENT:
      return {400, "INVALID_ARGUMENT"};
    case grpc::StatusCode::FAILED_PRECONDITION:
      return {400, "FAILED_PRECONDITION"};
    case grpc::StatusCode::UNAUTHENTICATED:
      return {401, "UNAUTHENTICATED"};
    case grpc::StatusCode::NOT_FOUND:
      return {404, "NOT_FOUND"};
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return {429, "RESOURCE_EXHAUSTED"};
    case grpc::StatusCode::UNAVAILABLE:
      return {503, "UNAVAILABLE"};
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return {504, "DEADLINE_EXCEEDED"};
    default:
      return {500, "INTERNAL"};
  }
}

// `http_code` 0: the one that corresponds to `code`.
void send_error(httplib::Response& res, grpc::StatusCode code, const std::string& message,
                const std::string& field = "", int http_code = 0) {
  auto [http, name] = http_status(code);
  if (http_code != 0) http = http_code;
  nlohmann::json error = {{"code", http}, {"status", name}, {"message", message}};
  if (!field.empty()) error["field"] = field;
  res.status = http;
  // Replace, not throw, should a message quote bytes that are not UTF-8.
  res.set_content(nlohmann::json{{"error", error}}.dump(-1, ' ', false,
                                                        nlohmann::json::error_handler_t::replace),
                  kJson);
}

// A parameter error found by the gateway itself, before any RPC.
void send_invalid(httplib::Response& res, const std::string& field, const std::string& message) {
  send_error(res, grpc::StatusCode::INVALID_ARGUMENT, field + ": " + message, field);
}

void send_status(httplib::Response& res, const grpc::ClientContext& context,
                 const grpc::Status& status) {
  std::string field;
  const auto& md = context.GetServerTrailingMetadata();
  if (const auto it = md.find("field"); it != md.end()) {
    field = convert::from_metadata({it->second.data(), it->second.size()});
  }
  send_error(res, status.error_code(), status.error_message(), field);
}

void send_message(httplib::Response& res, const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  std::string json;
  if (!google::protobuf::util::MessageToJsonString(message, &json, options).ok()) {
    send_error(res, grpc::StatusCode::INTERNAL, "cannot print the response as JSON");
    return;
  }
  res.set_content(json, kJson);
}

// Protobuf cannot send a string field that is not UTF-8 (the RPC would fail as INTERNAL), so
// the path and every query parameter are checked first: false, and a 400 sent, otherwise.
bool utf8_request(const httplib::Request& req, httplib::Response& res) {
  if (!is_utf8(req.path)) {
    send_invalid(res, "path", "not UTF-8");
    return false;
  }
  for (const auto& [name, value] : req.params) {
    if (!is_utf8(name)) {
      send_invalid(res, "query", "a parameter name is not UTF-8");
      return false;
    }
    if (!is_utf8(value)) {
      send_invalid(res, name, "not UTF-8");
      return false;
    }
  }
  return true;
}

// Responses are always whole documents: a Range header is not served (cpp-httplib would cut
// JSON, errors included, into a 206 or multipart reply). The Request is httplib's own non-const
// object, handed to the hooks as const.
void ignore_ranges(const httplib::Request& req) {
  const_cast<httplib::Request&>(req).ranges.clear();
}

// The body through cpp-httplib's ContentReader, at most `limit` bytes once any Content-Encoding
// is undone: httplib 0.11 holds to set_payload_max_length only a body with a Content-Length,
// and would read a chunked, unsized or compressed one whole. Reading it (rather than refusing
// it unread) keeps a keep-alive connection in step; past the limit the rest is read and
// dropped, up to 16 times the limit. False, and the error sent, otherwise.
bool read_body(const httplib::Request& req, const httplib::ContentReader& reader, std::size_t limit,
               httplib::Response& res, std::string& body) {
  std::size_t seen = 0;
  const auto receive = [&](const char* data, std::size_t n) {
    seen += n;
    if (seen <= limit) body.append(data, n);
    return seen <= 16 * limit;
  };
  const bool multipart = req.is_multipart_form_data();
  const bool read = multipart
                        ? reader([](const httplib::MultipartFormData&) { return true; }, receive)
                        : reader(receive);
  if (seen > limit || res.status == 413) {
    send_error(res, grpc::StatusCode::RESOURCE_EXHAUSTED, "the request body is too large", "", 413);
  } else if (!read) {
    send_error(res, grpc::StatusCode::INVALID_ARGUMENT, "the request body cannot be read");
  } else if (multipart) {
    send_error(res, grpc::StatusCode::INVALID_ARGUMENT, "multipart bodies are not accepted");
  } else {
    return true;
  }
  return false;
}

// A POST route's handler, given the body that read_body read.
using BodyHandler =
    std::function<void(const httplib::Request&, const std::string& body, httplib::Response&)>;

// A route's handler, run after the checks that every request needs.
httplib::Server::Handler checked(httplib::Server::Handler handler) {
  return [handler = std::move(handler)](const httplib::Request& req, httplib::Response& res) {
    if (utf8_request(req, res)) handler(req, res);
  };
}

// The caller's token goes on as gRPC metadata; the service decides. A value that metadata
// cannot hold is no token a client could send: it goes encoded, to fail like a wrong one.
void forward_auth(const httplib::Request& req, grpc::ClientContext& context) {
  if (req.has_header("Authorization")) {
    const std::string value = req.get_header_value("Authorization");
    context.AddMetadata("authorization",
                        convert::is_metadata_text(value) ? value : convert::to_metadata(value));
  }
}

// An integer query parameter: false (and a 400 sent) if present and not an int32.
bool int_param(const httplib::Request& req, httplib::Response& res, const std::string& name,
               std::int32_t& out) {
  if (!req.has_param(name.c_str())) return true;
  const std::string text = req.get_param_value(name.c_str());
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  if (ec != std::errc() || end != text.data() + text.size()) {
    send_invalid(res, name, "'" + text + "' is not an integer");
    return false;
  }
  return true;
}

constexpr std::size_t kHttpThreads = 64;

// The page's own files only: no script, style, font or connection elsewhere (no network at run
// time), no inline script, no framing.
constexpr const char* kPagePolicy =
    "default-src 'none'; script-src 'self'; style-src 'self'; connect-src 'self'; "
    "img-src 'self' data:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

// A file of the page (server/ui/, compiled in). Browsers revalidate each use (no-cache) with its
// ETag, so a new edwardsd's page is never mixed with an old one's files; 304 when unchanged.
void send_asset(const httplib::Request& req, httplib::Response& res, const UiAsset& asset) {
  res.set_header("ETag", asset.etag);
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Content-Type-Options", "nosniff");
  if (std::string_view(asset.content_type).starts_with("text/html")) {
    res.set_header("Content-Security-Policy", kPagePolicy);
    res.set_header("Referrer-Policy", "no-referrer");
  }
  if (req.get_header_value("If-None-Match") == asset.etag) {
    res.status = 304;
    return;
  }
  const std::string_view body = asset.body();
  res.set_content(body.data(), body.size(), asset.content_type);
}

}  // namespace

HttpGateway::HttpGateway(std::shared_ptr<grpc::Channel> channel, std::size_t max_body_bytes,
                         std::function<std::string()> metrics)
    : jobs_(v1::Jobs::NewStub(channel)),
      results_(v1::Results::NewStub(channel)),
      health_(grpc::health::v1::Health::NewStub(channel)),
      metrics_(std::move(metrics)),
      http_(std::make_unique<GatewayServer>()),
      max_body_bytes_(max_body_bytes) {
  http_->set_payload_max_length(max_body_bytes);
  // Without TCP_NODELAY every response waits ~40 ms for the client's delayed ACK (headers
  // and body are separate writes): measured 146 requests/s on one connection before.
  http_->set_tcp_nodelay(true);
  // A keep-alive connection holds a pool thread between its requests; cpp-httplib's default
  // of 8 threads would leave the 9th concurrent client waiting for a free one.
  http_->new_task_queue = [] { return new httplib::ThreadPool(kHttpThreads); };
  http_->set_logger([](const httplib::Request& req, const httplib::Response& res) {
    if (t_exchanges == nullptr) return;
    t_exchanges->push_back({req.method, req.path, res.status, res.get_header_value("Content-Type"),
                            res.get_header_value("Content-Encoding"), res.body});
  });
  add_routes();
}

HttpGateway::~HttpGateway() { stop(); }

int HttpGateway::start(const std::string& address) {
  const auto colon = address.rfind(':');
  int port = -1;
  if (colon != std::string::npos) {
    const std::string p = address.substr(colon + 1);
    std::from_chars(p.data(), p.data() + p.size(), port);
  }
  if (port < 0) throw std::runtime_error("--http " + address + ": expected HOST:PORT");
  const std::string host = address.substr(0, colon);
  // SO_REUSEADDR only: cpp-httplib's default adds SO_REUSEPORT, with which a second edwardsd on
  // the same port starts too and the kernel splits the clients between two databases.
  http_->set_socket_options([this](socket_t fd) {
    const int yes = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
    listen_fd_ = fd;
  });
  if (port == 0) {
    port = http_->bind_to_any_port(host);
  } else if (!http_->bind_to_port(host, port)) {
    port = -1;
  }
  if (port <= 0) throw std::runtime_error("cannot listen on " + address + " (HTTP)");
  // The libcpp-httplib build listens with a backlog of 5: 64 clients connecting at once lose
  // SYNs and wait out the 1 s retransmission. Listening again on the socket resizes its queue.
  if (listen_fd_ >= 0) ::listen(listen_fd_, SOMAXCONN);
  thread_ = std::thread([this] { http_->listen_after_bind(); });
  return port;
}

void HttpGateway::stop() {
  if (!thread_.joinable()) return;
  http_->stop();
  thread_.join();
}

std::vector<HttpExchange> HttpGateway::serve(std::string_view input) {
  std::vector<HttpExchange> exchanges;
  const Recording recording(exchanges);
  StringStream stream(input);
  const std::size_t max_requests = http_->keep_alive_max_count();
  bool closed = false;
  for (std::size_t i = 0; i < max_requests && !closed && stream.unread() > 0; ++i) {
    if (!http_->serve_one(stream, i + 1 == max_requests, closed)) break;
  }
  return exchanges;
}

void HttpGateway::add_routes() {
  http_->set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    ignore_ranges(req);
    // PRI (the HTTP/2 preface) is the one method httplib reads a body for with no way to
    // register a bounded reader; nothing serves it.
    if (req.method != "PRI") return httplib::Server::HandlerResponse::Unhandled;
    send_error(res, grpc::StatusCode::NOT_FOUND, "PRI " + req.path + ": no such path");
    return httplib::Server::HandlerResponse::Handled;
  });
  // Unknown paths, refused bodies (over the size limit) and requests cpp-httplib cannot parse
  // get the same error document.
  http_->set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    ignore_ranges(req);
    if (!res.body.empty()) return;
    const int http = res.status;
    if (http == 404) {
      send_error(res, grpc::StatusCode::NOT_FOUND, req.method + " " + req.path + ": no such path");
    } else if (http == 413) {
      send_error(res, grpc::StatusCode::RESOURCE_EXHAUSTED, "the request body is too large", "",
                 413);
    } else if (http == 414) {
      send_error(res, grpc::StatusCode::INVALID_ARGUMENT,
                 "the request line is longer than " +
                     std::to_string(CPPHTTPLIB_REQUEST_URI_MAX_LENGTH) + " bytes",
                 "", 414);
    } else if (http == 416) {  // a Range header that does not parse; ranges are not served
      send_error(res, grpc::StatusCode::INVALID_ARGUMENT, "Range: not a byte range");
    } else if (http >= 500) {
      send_error(res, grpc::StatusCode::INTERNAL, "internal error", "", http);
    } else {
      send_error(res, grpc::StatusCode::INVALID_ARGUMENT, "malformed request", "", http);
    }
  });
  // A handler that throws is a bug; the client still gets the error document.
  http_->set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr error) {
        std::string what = "unknown exception";
        try {
          std::rethrow_exception(error);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        send_error(res, grpc::StatusCode::INTERNAL, "internal error: " + what);
      });

  // The routes that put request strings into protobuf messages check them first.
  const auto get = [this](const std::string& pattern, httplib::Server::Handler handler) {
    http_->Get(pattern, checked(std::move(handler)));
  };
  const auto post = [this](const std::string& pattern, BodyHandler handler) {
    http_->Post(pattern, [this, handler = std::move(handler)](
                             const httplib::Request& req, httplib::Response& res,
                             const httplib::ContentReader& reader) {
      std::string body;
      if (read_body(req, reader, max_body_bytes_, res, body) && utf8_request(req, res)) {
        handler(req, body, res);
      }
    });
  };

  http_->Get("/healthz", [this](const httplib::Request&, httplib::Response& res) {
    grpc::ClientContext context;
    grpc::health::v1::HealthCheckResponse response;
    const grpc::Status status =
        health_->Check(&context, grpc::health::v1::HealthCheckRequest(), &response);
    const bool serving =
        status.ok() && response.status() == grpc::health::v1::HealthCheckResponse::SERVING;
    res.status = serving ? 200 : 503;
    res.set_content(nlohmann::json{{"status", serving ? "SERVING" : "NOT_SERVING"}}.dump(), kJson);
  });

  http_->Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(metrics_(), "text/plain; version=0.0.4");
  });

  // The page (server/ui/): at / and /ui/, its files under /ui/.
  http_->Get("/", [](const httplib::Request& req, httplib::Response& res) {
    send_asset(req, res, *find_ui_asset("/ui/index.html"));
  });
  http_->Get(R"(/ui/[\s\S]*)", [](const httplib::Request& req, httplib::Response& res) {
    const UiAsset* asset = find_ui_asset(req.path == "/ui/" ? "/ui/index.html" : req.path);
    if (asset == nullptr) {
      return send_error(res, grpc::StatusCode::NOT_FOUND,
                        req.method + " " + req.path + ": no such path");
    }
    send_asset(req, res, *asset);
  });

  post("/v1/jobs",
       [this](const httplib::Request& req, const std::string& body, httplib::Response& res) {
         if (!is_utf8(body)) return send_invalid(res, "scene_json", "not UTF-8");
         v1::SubmitJobRequest request;
         request.set_scene_json(body);
         request.set_request_id(req.get_param_value("request_id"));
         std::int32_t priority = 0;
         if (!int_param(req, res, "priority", priority)) return;
         request.set_priority(priority);
         for (std::size_t i = 0; i < req.get_param_value_count("label"); ++i) {
           const std::string label = req.get_param_value("label", i);
           const auto eq = label.find('=');
           (*request.mutable_labels())[label.substr(0, eq)] =
               eq == std::string::npos ? "" : label.substr(eq + 1);
         }
         grpc::ClientContext context;
         forward_auth(req, context);
         v1::Job job;
         const grpc::Status status = jobs_->SubmitJob(&context, request, &job);
         status.ok() ? send_message(res, job) : send_status(res, context, status);
       });

  get("/v1/jobs", [this](const httplib::Request& req, httplib::Response& res) {
    v1::ListJobsRequest request;
    std::int32_t page_size = 0;
    if (!int_param(req, res, "page_size", page_size)) return;
    request.set_page_size(page_size);
    request.set_page_token(req.get_param_value("page_token"));
    request.set_label(req.get_param_value("label"));
    if (req.has_param("state")) {
      v1::Job::State state;
      const std::string name = req.get_param_value("state");
      if (!v1::Job::State_Parse(name, &state)) {
        send_invalid(res, "state", std::string("'").append(name).append("' is not a job state"));
        return;
      }
      request.set_state(state);
    }
    grpc::ClientContext context;
    v1::ListJobsResponse response;
    const grpc::Status status = jobs_->ListJobs(&context, request, &response);
    status.ok() ? send_message(res, response) : send_status(res, context, status);
  });

  get(R"(/v1/jobs/([^/:]+))", [this](const httplib::Request& req, httplib::Response& res) {
    v1::GetJobRequest request;
    request.set_name("jobs/" + req.matches[1].str());
    grpc::ClientContext context;
    v1::Job job;
    const grpc::Status status = jobs_->GetJob(&context, request, &job);
    status.ok() ? send_message(res, job) : send_status(res, context, status);
  });

  post(R"(/v1/jobs/([^/:]+):cancel)",
       [this](const httplib::Request& req, const std::string&, httplib::Response& res) {
         v1::CancelJobRequest request;
         request.set_name("jobs/" + req.matches[1].str());
         grpc::ClientContext context;
         forward_auth(req, context);
         v1::Job job;
         const grpc::Status status = jobs_->CancelJob(&context, request, &job);
         status.ok() ? send_message(res, job) : send_status(res, context, status);
       });

  post(R"(/v1/jobs/([^/:]+):extend)",
       [this](const httplib::Request& req, const std::string& body, httplib::Response& res) {
         v1::ExtendJobRequest request;
         request.set_name("jobs/" + req.matches[1].str());
         // {"taps": N}: the new total.
         const nlohmann::json j = nlohmann::json::parse(body, nullptr, false);
         if (!j.is_object() || !j.contains("taps") || !j["taps"].is_number_integer()) {
           send_invalid(res, "taps", "the body must be {\"taps\": N}");
           return;
         }
         request.set_taps(j["taps"].get<std::int32_t>());
         grpc::ClientContext context;
         forward_auth(req, context);
         v1::Job job;
         const grpc::Status status = jobs_->ExtendJob(&context, request, &job);
         status.ok() ? send_message(res, job) : send_status(res, context, status);
       });

  get(R"(/v1/jobs/([^/:]+)/taps)", [this](const httplib::Request& req, httplib::Response& res) {
    v1::ListTapsRequest request;
    request.set_parent("jobs/" + req.matches[1].str());
    std::int32_t page_size = 0;
    if (!int_param(req, res, "page_size", page_size)) return;
    request.set_page_size(page_size);
    request.set_page_token(req.get_param_value("page_token"));
    const std::string format = req.get_param_value("format");
    if (!format.empty() && format != "csv" && format != "json") {
      send_invalid(res, "format", "csv or json");
      return;
    }
    grpc::ClientContext context;
    v1::ListTapsResponse response;
    const grpc::Status status = results_->ListTaps(&context, request, &response);
    if (!status.ok()) return send_status(res, context, status);
    if (format != "csv") return send_message(res, response);
    const bool with_stress = response.taps_size() > 0 && response.taps(0).has_stress();
    std::string csv = TapCsvWriter::header(with_stress) + '\n';
    for (const v1::Tap& t : response.taps()) {
      csv += TapCsvWriter::row(convert::to_record(t), with_stress);
    }
    res.set_content(csv, "text/csv");
  });

  get("/v1/analysis", [this](const httplib::Request& req, httplib::Response& res) {
    v1::GetAnalysisRequest request;
    const std::string jobs = req.get_param_value("jobs");
    for (std::size_t start = 0; start < jobs.size();) {
      const std::size_t comma = std::min(jobs.find(',', start), jobs.size());
      if (comma > start) request.add_jobs(jobs.substr(start, comma - start));
      start = comma + 1;
    }
    request.set_reference(req.get_param_value("reference"));
    std::int32_t discard = 0;
    std::int32_t bootstrap = 0;
    // discard=auto: each series' own MSER-5 transient (GetAnalysisRequest.discard_transient).
    const bool discard_auto = req.get_param_value("discard") == "auto";
    if ((!discard_auto && !int_param(req, res, "discard", discard)) ||
        !int_param(req, res, "bootstrap", bootstrap)) {
      return;
    }
    request.set_discard(discard);
    request.set_discard_transient(discard_auto);
    request.set_bootstrap(bootstrap);
    request.set_method(req.get_param_value("method"));
    const std::string curves = req.get_param_value("curves");
    request.set_curves(curves == "true" || curves == "1");
    if (req.has_param("seed")) {
      std::uint64_t seed = 0;
      const std::string text = req.get_param_value("seed");
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), seed);
      if (ec != std::errc() || end != text.data() + text.size()) {
        return send_invalid(res, "seed", "'" + text + "' is not an unsigned integer");
      }
      request.set_seed(seed);
    }
    grpc::ClientContext context;
    v1::Analysis analysis;
    const grpc::Status status = results_->GetAnalysis(&context, request, &analysis);
    if (!status.ok()) return send_status(res, context, status);
    res.set_content(analysis.json(), kJson);  // the `edwards analyze` document itself
  });

  // Bodies sent where no route takes one are read too (bounded) before the 404, so that the
  // connection stays in step. ("[\s\S]*": '.' does not match a decoded %0A.)
  const auto no_route = [this](const httplib::Request& req, httplib::Response& res,
                               const httplib::ContentReader& reader) {
    std::string body;
    if (read_body(req, reader, max_body_bytes_, res, body)) {
      send_error(res, grpc::StatusCode::NOT_FOUND, req.method + " " + req.path + ": no such path");
    }
  };
  const std::string any = R"([\s\S]*)";
  http_->Post(any, no_route);
  http_->Put(any, no_route);
  http_->Patch(any, no_route);
  http_->Delete(any, no_route);
}

}  // namespace edwards::server
