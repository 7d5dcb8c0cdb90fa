#include "tests/fuzz/http/request_text.h"

#include <array>
#include <cstdio>
#include <string_view>
#include <vector>

namespace edwards::fuzz {
namespace {

struct Route {
  const char* method;
  const char* path;  // "{id}" is replaced by the id string
};

constexpr std::array<Route, 8> kRoutes = {{{"GET", "/healthz"},
                                           {"GET", "/metrics"},
                                           {"POST", "/v1/jobs"},
                                           {"GET", "/v1/jobs"},
                                           {"GET", "/v1/jobs/{id}"},
                                           {"POST", "/v1/jobs/{id}:cancel"},
                                           {"GET", "/v1/jobs/{id}/taps"},
                                           {"GET", "/v1/analysis"}}};

constexpr std::array<const char*, 7> kMethods = {"GET",  "POST",    "PUT",  "DELETE",
                                                 "HEAD", "OPTIONS", "PATCH"};

// Every query parameter the gateway reads.
constexpr std::array<const char*, 14> kParams = {
    "page_size", "page_token", "request_id", "priority",  "label",  "state",  "jobs",
    "reference", "format",     "discard",    "bootstrap", "method", "curves", "seed"};

std::string percent_encoded(std::string_view s) {
  std::string out;
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' ||
        c == '.' || c == '_' || c == '~') {
      out += ch;
    } else {
      char hex[4];
      std::snprintf(hex, sizeof(hex), "%%%02X", c);
      out += hex;
    }
  }
  return out;
}

// Header lines cannot hold CR or LF (raw mode covers those); names not ':' either.
std::string header_text(std::string s, bool name) {
  std::erase_if(s, [name](char c) { return c == '\r' || c == '\n' || (name && c == ':'); });
  return s;
}

// Sets `dotted` ("protocol.taps", "grains.0.count") to `value` (JSON, or else the text as a
// string), creating objects on the way.
void set_dotted(nlohmann::json& scene, const std::string& dotted, const std::string& value) {
  nlohmann::json* at = &scene;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = std::min(dotted.find('.', start), dotted.size());
    const std::string key = dotted.substr(start, dot - start);
    if (at->is_array() && !key.empty() && key.size() < 3 &&
        key.find_first_not_of("0123456789") == std::string::npos) {
      const std::size_t index = std::stoul(key);
      if (index >= at->size()) return;
      at = &(*at)[index];
    } else {
      if (!at->is_object()) *at = nlohmann::json::object();
      at = &(*at)[key];
    }
    if (dot == dotted.size()) break;
    start = dot + 1;
  }
  const nlohmann::json parsed = nlohmann::json::parse(value, nullptr, false);
  *at = parsed.is_discarded() ? nlohmann::json(value) : parsed;
}

std::string chunked(const std::string& body, std::size_t chunk) {
  std::string out;
  for (std::size_t at = 0; at < body.size(); at += chunk) {
    const std::string piece = body.substr(at, chunk);
    char size[32];
    std::snprintf(size, sizeof(size), "%zx\r\n", piece.size());
    out += size + piece + "\r\n";
  }
  return out + "0\r\n\r\n";
}

}  // namespace

std::string request_text(ByteReader& in, const RequestContext& context) {
  const std::uint8_t route_byte = in.byte() % (kRoutes.size() + 1);
  const std::uint8_t method_byte = in.byte() % (kMethods.size() + 2);
  const std::uint8_t auth = in.byte() % 4;
  std::string method;
  std::string path;
  if (route_byte == kRoutes.size()) {
    method = header_text(in.string(), true);
    path = header_text(in.string(), false);
    std::erase(method, ' ');
    std::erase(path, ' ');
  } else {
    const Route& route = kRoutes[route_byte];
    method = route.method;
    path = route.path;
    if (const auto at = path.find("{id}"); at != std::string::npos) {
      path.replace(at, 4, percent_encoded(in.string()));
    }
  }
  if (method_byte == kMethods.size() + 1) {
    method = header_text(in.string(), true);
    std::erase(method, ' ');
  } else if (method_byte > 0) {
    method = kMethods[method_byte - 1];
  }

  std::string query;
  const int params = in.byte() % 16;
  for (int k = 0; k < params; ++k) {
    const std::uint8_t key = in.byte();
    const std::string name = key < kParams.size() ? kParams[key] : in.string();
    query +=
        (query.empty() ? "?" : "&") + percent_encoded(name) + "=" + percent_encoded(in.string());
  }

  std::string headers = "Host: fuzz\r\n";
  if (auth == 1) headers += "Authorization: Bearer " + context.token + "\r\n";
  if (auth == 2) headers += "Authorization: Bearer " + header_text(in.string(), false) + "\r\n";
  if (auth == 3) headers += "Authorization: " + header_text(in.string(), false) + "\r\n";
  const int extra = in.byte() % 4;
  for (int k = 0; k < extra; ++k) {
    const std::string name = header_text(in.string(), true);
    headers += name + ": " + header_text(in.string(), false) + "\r\n";
  }

  std::string body;
  bool chunk = false;
  std::size_t declared = 0;
  switch (in.byte() % 6) {
    case 0:
      break;
    case 1:
      body = in.string();
      break;
    case 2: {
      nlohmann::json scene = context.scene;
      const int changes = in.byte() % 8;
      for (int k = 0; k < changes; ++k) {
        const std::string key = in.string();
        set_dotted(scene, key, in.string());
      }
      // Keys may not be UTF-8 (string bodies send such bytes as they are).
      body = scene.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
      break;
    }
    case 3: {
      // Large bodies, to just past the 4 MiB limit (413). Only where a body is read: after a
      // GET, megabytes would be parsed as further requests a byte at a time (10 s under ASan).
      const bool reads_body =
          method == "POST" || method == "PUT" || method == "PATCH" || method == "DELETE";
      const std::size_t size = static_cast<std::size_t>(in.byte() % (reads_body ? 66 : 2)) << 16;
      std::string unit = in.string();
      if (unit.empty()) unit = " ";
      body.reserve(size);
      while (body.size() < size) body += unit;
      break;
    }
    case 4:
      chunk = true;
      body = in.string();
      break;
    case 5:
      body = in.string();
      declared = in.byte();
      break;
  }
  std::string text = method + " " + path + query + " HTTP/1.1\r\n" + headers;
  if (chunk) {
    text += "Transfer-Encoding: chunked\r\n\r\n" + chunked(body, 1 + in.byte() % 64);
  } else {
    const std::size_t length = declared != 0 ? declared : body.size();
    if (!body.empty() || declared != 0 || method == "POST") {  // as clients send it
      text += "Content-Length: " + std::to_string(length) + "\r\n";
    }
    text += "\r\n" + body;
  }
  return text;
}

}  // namespace edwards::fuzz
