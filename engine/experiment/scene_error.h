#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace edwards {

// `text` with control characters written as \xNN.
std::string escape_control_characters(std::string_view text);

// A problem in a scene, naming the offending key by its JSON path ("protocol.pulse_accel",
// "grains[1].circumradius"). Every input error of the engine is one of these.
class SceneError : public std::runtime_error {
 public:
  // what() is a C string, which a key holding NUL (JSON allows "\u0000") would cut short: its
  // control characters are escaped there; field() is the key as it is.
  SceneError(std::string field, const std::string& message)
      : std::runtime_error(escape_control_characters(field + ": " + message)),
        field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

}  // namespace edwards
