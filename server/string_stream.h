#pragma once

#include <httplib.h>

#include <cstddef>
#include <string>
#include <string_view>

namespace edwards::server {

// An httplib::Stream over memory: reads the bytes a client would send, keeps what the server
// writes back. Lets the gateway handle a request without a socket (tests, fuzzing).
class StringStream final : public httplib::Stream {
 public:
  explicit StringStream(std::string_view input) : input_(input) {}

  bool is_readable() const override { return true; }  // like a socket with data pending
  bool is_writable() const override { return true; }
  ssize_t read(char* ptr, std::size_t size) override;
  ssize_t write(const char* ptr, std::size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  socket_t socket() const override { return INVALID_SOCKET; }

  std::size_t unread() const { return input_.size() - position_; }
  const std::string& output() const { return output_; }

 private:
  std::string_view input_;
  std::size_t position_ = 0;
  std::string output_;
};

}  // namespace edwards::server
