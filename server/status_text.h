#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace edwards::server {

// The text of an RPC status that may quote a request (a scene's unknown key, a job name):
// control characters written as \xNN, since gRPC cuts a status message at a NUL byte, and at
// most `limit` bytes (cut at a UTF-8 boundary, "..." appended), since status and trailing
// metadata share gRPC's 8 KiB limit on metadata.
inline constexpr std::size_t kMaxStatusText = 1024;
std::string status_text(std::string_view text, std::size_t limit = kMaxStatusText);

}  // namespace edwards::server
