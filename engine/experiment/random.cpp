#include "engine/experiment/random.h"

#include <sstream>
#include <stdexcept>

namespace edwards {

std::uint64_t Random::below(std::uint64_t n) {
  // Rejection: draw until the value falls below the largest multiple of n.
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  std::uint64_t v = engine_();
  while (v >= limit) v = engine_();
  return v % n;
}

std::string Random::state() const {
  std::ostringstream s;
  s << engine_;
  return s.str();
}

void Random::set_state(const std::string& text) {
  std::istringstream s(text);
  s >> engine_;
  if (!s) throw std::invalid_argument("invalid random generator state");
}

}  // namespace edwards
