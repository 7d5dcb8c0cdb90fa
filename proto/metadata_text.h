#pragma once

#include <string>
#include <string_view>

namespace edwards::convert {

// gRPC metadata values (of keys without -bin) may hold printable ASCII only: gRPC aborts the
// process on anything else. Text taken from a request, such as a scene's unknown key named in
// the trailing metadata `field`, goes in percent-encoded: bytes outside 0x20-0x7E, and '%'
// itself, as %XX (the scheme of grpc-message). from_metadata undoes it.
bool is_metadata_text(std::string_view text);
std::string to_metadata(std::string_view text);
std::string from_metadata(std::string_view value);

}  // namespace edwards::convert
