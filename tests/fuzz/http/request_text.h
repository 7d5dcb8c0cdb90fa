#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "tests/fuzz/http/byte_reader.h"

namespace edwards::fuzz {

// What the structured decoder needs to reach deep paths: the server's token and a valid scene
// to derive bodies from.
struct RequestContext {
  std::string token;
  nlohmann::json scene;
};

// A well-formed HTTP/1.1 request decoded from fuzz bytes, so that the fuzzer spends its time
// in our handlers rather than in learning the syntax:
//   route byte     one of the gateway's routes (method and path), or a free method and path
//   method byte    0: the route's own; else GET POST PUT DELETE HEAD OPTIONS PATCH, or a string
//   auth byte      none, the right bearer token, "Bearer " + string, or a string
//   id string      for the routes with {id}
//   params         count byte, then each a key byte (a known parameter, or a string) and a
//                  value string; percent-encoded into the query
//   headers        count byte, then name and value strings (CR, LF removed)
//   body           kind byte: none; a string; the scene with dotted keys set to JSON values;
//                  a string repeated to N x 64 KiB (up to 65 with a body-reading method);
//                  chunked; a Content-Length that lies
std::string request_text(ByteReader& in, const RequestContext& context);

}  // namespace edwards::fuzz
