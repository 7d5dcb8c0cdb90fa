#include "server/string_stream.h"

#include <algorithm>
#include <cstring>

namespace edwards::server {

ssize_t StringStream::read(char* ptr, std::size_t size) {
  const std::size_t n = std::min(size, unread());
  if (n == 0) return 0;  // the end of the input, as a closed connection
  std::memcpy(ptr, input_.data() + position_, n);
  position_ += n;
  return static_cast<ssize_t>(n);
}

ssize_t StringStream::write(const char* ptr, std::size_t size) {
  output_.append(ptr, size);
  return static_cast<ssize_t>(size);
}

void StringStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  ip = "127.0.0.1";
  port = 0;
}

void StringStream::get_local_ip_and_port(std::string& ip, int& port) const {
  ip = "127.0.0.1";
  port = 0;
}

}  // namespace edwards::server
