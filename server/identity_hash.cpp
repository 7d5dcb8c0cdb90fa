#include "server/identity_hash.h"

#include <cinttypes>
#include <cstdint>
#include <cstdio>

namespace edwards::server {

std::string identity_hash(const std::vector<std::string>& fields) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  const auto add = [&h](unsigned char c) {
    h ^= c;
    h *= 0x100000001b3ull;
  };
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) add('\0');
    for (const char c : fields[i]) add(static_cast<unsigned char>(c));
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016" PRIx64, h);
  return hex;
}

}  // namespace edwards::server
