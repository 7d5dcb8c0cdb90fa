#pragma once

#include <string>

namespace edwards::server {

// One line on stderr, "edwardsd: <UTC time> <message>", written in one call so that lines of
// different threads do not interleave.
void log_line(const std::string& message);

}  // namespace edwards::server
