#include "server/status_text.h"

#include "engine/experiment/scene_error.h"

namespace edwards::server {

std::string status_text(std::string_view text, std::size_t limit) {
  std::string out = escape_control_characters(text);
  if (out.size() <= limit) return out;
  std::size_t end = limit;
  while (end > 0 && (static_cast<unsigned char>(out[end]) & 0xC0) == 0x80) --end;
  return out.substr(0, end) + "...";
}

}  // namespace edwards::server
