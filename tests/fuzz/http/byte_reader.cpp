#include "tests/fuzz/http/byte_reader.h"

#include <algorithm>

namespace edwards::fuzz {

std::uint8_t ByteReader::byte() {
  if (empty()) return 0;
  return static_cast<std::uint8_t>(data_[position_++]);
}

std::string ByteReader::string() {
  std::size_t length = byte();
  if (length == 255) length = std::size_t{byte()} << 8 | byte();
  length = std::min(length, data_.size() - std::min(position_, data_.size()));
  std::string s(data_.substr(std::min(position_, data_.size()), length));
  position_ += length;
  return s;
}

std::string ByteReader::rest() {
  std::string s(data_.substr(std::min(position_, data_.size())));
  position_ = data_.size();
  return s;
}

}  // namespace edwards::fuzz
