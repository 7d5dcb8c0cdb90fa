#include "engine/experiment/number_format.h"

#include <charconv>
#include <cmath>

namespace edwards {

void append_number(std::string& out, double value) {
  if (!std::isfinite(value)) return;
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

std::string format_number(double value) {
  std::string s;
  append_number(s, value);
  return s;
}

}  // namespace edwards
