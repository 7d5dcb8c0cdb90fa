#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace edwards::fuzz {

// Reads a fuzz input front to back: bytes, and strings prefixed by their length (one byte;
// 255 then two more bytes, big-endian, for longer ones). Past the end: zeros and empty or
// truncated strings, so every input decodes.
class ByteReader {
 public:
  explicit ByteReader(std::string_view data) : data_(data) {}

  std::uint8_t byte();
  std::string string();
  std::string rest();
  bool empty() const { return position_ >= data_.size(); }

 private:
  std::string_view data_;
  std::size_t position_ = 0;
};

}  // namespace edwards::fuzz
