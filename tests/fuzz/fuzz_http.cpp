// libFuzzer target: any bytes as requests to the HTTP gateway of a real edwardsd (store on a
// temporary SQLite file, the gRPC services over an in-process channel, no sockets, no engine
// runs). After a first byte 'R' the input is raw bytes, parsed by cpp-httplib as a connection's
// input (several requests in a row); after any other, a structured request decoded by
// tests/fuzz/http/request_text.h, which reaches the handlers quickly. The seeds are
// tests/fuzz/corpus_http (written by make_corpus_http.py). The contract, for every response:
//   - the status is 200, 400, 401, 404, 413, 414 or 429 (no 5xx from any input);
//   - every other status has the error document {"error": {"code", "status", "message",
//     "field"?}} with code == the status and a non-empty message; JSON routes send JSON;
//   - a refused request leaves the stored jobs and the queue as they were, and each accepted
//     POST adds at most one job;
// and no crash, leak or undefined behaviour (ASan, UBSan).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>

#include "tests/fuzz/http/byte_reader.h"
#include "tests/fuzz/http/request_text.h"
#include "tests/fuzz/http/service.h"

namespace {

using edwards::server::HttpExchange;

[[noreturn]] void violated(const HttpExchange& e, const std::string& what) {
  std::fprintf(stderr, "contract violated: %s\n  %s %s -> %d\n  body: %.2000s\n", what.c_str(),
               e.method.c_str(), e.path.c_str(), e.status, e.body.c_str());
  std::abort();
}

// The gRPC code names the gateway may send for each HTTP status.
bool status_name_fits(int http, const std::string& name) {
  static const std::set<std::pair<int, std::string>> kFits = {
      {400, "INVALID_ARGUMENT"},  {400, "FAILED_PRECONDITION"}, {401, "UNAUTHENTICATED"},
      {404, "NOT_FOUND"},         {413, "RESOURCE_EXHAUSTED"},  {414, "INVALID_ARGUMENT"},
      {429, "RESOURCE_EXHAUSTED"}};
  return kFits.count({http, name}) > 0;
}

void check_error_document(const HttpExchange& e) {
  if (e.method == "HEAD") return;           // no body
  if (!e.content_encoding.empty()) return;  // compressed on request: not ours to decode
  const nlohmann::json doc = nlohmann::json::parse(e.body, nullptr, false);
  if (doc.is_discarded() || !doc.is_object() || doc.size() != 1 || !doc.contains("error")) {
    violated(e, "the error body is not {\"error\": {...}}");
  }
  const nlohmann::json& error = doc["error"];
  if (!error.is_object()) violated(e, "error is not an object");
  for (const auto& [key, value] : error.items()) {
    if (key != "code" && key != "status" && key != "message" && key != "field") {
      violated(e, "unexpected key error." + key);
    }
  }
  if (!error.contains("code") || !error["code"].is_number_integer() || error["code"] != e.status) {
    violated(e, "error.code is not the HTTP status");
  }
  if (!error.contains("status") || !error["status"].is_string() ||
      !status_name_fits(e.status, error["status"])) {
    violated(e, "error.status does not name the HTTP status");
  }
  if (!error.contains("message") || !error["message"].is_string() ||
      error["message"].get<std::string>().empty()) {
    violated(e, "error.message is missing or empty");
  }
  if (error.contains("field") &&
      (!error["field"].is_string() || error["field"].get<std::string>().empty())) {
    violated(e, "error.field is not a non-empty string");
  }
  if (e.content_type != "application/json") violated(e, "the error is not application/json");
}

void check_ok(const HttpExchange& e) {
  if (e.method == "HEAD" || !e.content_encoding.empty()) return;
  if (e.content_type != "application/json") return;  // /metrics, ?format=csv
  if (nlohmann::json::parse(e.body, nullptr, false).is_discarded()) {
    violated(e, "a 200 application/json body that is not JSON");
  }
}

void check(const HttpExchange& e) {
  switch (e.status) {
    case 200:
      return check_ok(e);
    case 400:
    case 401:
    case 404:
    case 413:
    case 414:
    case 429:
      return check_error_document(e);
    default:
      violated(e, "an undocumented status");
  }
}

edwards::fuzz::Service& service() {
  static auto* s = new edwards::fuzz::Service();  // lives to the end: no teardown per run
  return *s;
}

}  // namespace

// Each request allocates a lot (a SQLite connection per read, protobuf and JSON copies): a
// smaller quarantine than ASan's 256 MiB keeps freed memory hot and doubles the speed, at the
// price of catching a use after free only within the last 16 MiB freed.
extern "C" const char* __asan_default_options() { return "quarantine_size_mb=16"; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  edwards::fuzz::Service& s = service();
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  std::string input;
  if (!bytes.empty() && bytes[0] == 'R') {  // raw: the rest as a connection's bytes
    input = bytes.substr(1);
  } else {
    edwards::fuzz::ByteReader reader(bytes.empty() ? bytes : bytes.substr(1));
    input = edwards::fuzz::request_text(reader, {edwards::fuzz::Service::kToken, s.scene()});
  }
  const edwards::fuzz::StoredState before = s.state();
  const std::vector<HttpExchange> exchanges = s.gateway().serve(input);
  int accepted_posts = 0;  // each may add one job (submit) or end one (cancel)
  static const bool verbose = std::getenv("EDWARDS_FUZZ_VERBOSE") != nullptr;
  for (const HttpExchange& e : exchanges) {
    if (verbose) {
      std::fprintf(stderr, "%s %s -> %d %s\n  %.300s\n", e.method.c_str(), e.path.c_str(), e.status,
                   e.content_type.c_str(), e.body.c_str());
    }
    check(e);
    if (e.method == "POST" && e.status == 200) ++accepted_posts;
  }
  const edwards::fuzz::StoredState after = s.state();
  const std::int64_t added = after.total() - before.total();
  if ((accepted_posts == 0 && after != before) || added < 0 || added > accepted_posts) {
    std::fprintf(stderr,
                 "contract violated: %lld jobs added by %d accepted POSTs (stored jobs may change "
                 "only by those, one each)\n",
                 static_cast<long long>(added), accepted_posts);
    std::abort();
  }
  return 0;
}
