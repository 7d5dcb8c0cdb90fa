#include "proto/metadata_text.h"

#include <algorithm>
#include <cstdio>

namespace edwards::convert {
namespace {

bool printable(char c) { return c >= 0x20 && c <= 0x7E; }

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

bool is_metadata_text(std::string_view text) {
  return std::all_of(text.begin(), text.end(), printable);
}

std::string to_metadata(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (printable(c) && c != '%') {
      out += c;
    } else {
      char hex[4];
      std::snprintf(hex, sizeof(hex), "%%%02X", static_cast<unsigned char>(c));
      out += hex;
    }
  }
  return out;
}

std::string from_metadata(std::string_view value) {
  std::string out;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const bool escape = value[i] == '%' && i + 2 < value.size();
    const int hi = escape ? hex_digit(value[i + 1]) : -1;
    const int lo = escape ? hex_digit(value[i + 2]) : -1;
    if (hi >= 0 && lo >= 0) {
      out += static_cast<char>(hi * 16 + lo);
      i += 2;
    } else {
      out += value[i];  // not an escape: kept as it is
    }
  }
  return out;
}

}  // namespace edwards::convert
