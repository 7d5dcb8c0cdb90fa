#include "engine/experiment/trace.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "engine/experiment/number_format.h"

namespace edwards {

TraceWriter::TraceWriter(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) {
    throw std::runtime_error("cannot write trace file " + path + ": " + std::strerror(errno));
  }
  std::fputs("t,id,x,y,angle,vx,vy,omega\n", file_);
}

TraceWriter::~TraceWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void TraceWriter::write(const World& world) {
  line_.clear();
  for (int i = 0; i < world.body_count(); ++i) {
    const Vec2 x = world.position(i);
    const Vec2 v = world.velocity(i);
    append_number(line_, world.time());
    line_ += ',';
    line_ += std::to_string(i);
    for (double value : {x.x, x.y, world.angle(i), v.x, v.y, world.angular_velocity(i)}) {
      line_ += ',';
      append_number(line_, value);
    }
    line_ += '\n';
  }
  if (std::fwrite(line_.data(), 1, line_.size(), file_) != line_.size()) {
    throw std::runtime_error("cannot write trace file " + path_ + ": " + std::strerror(errno));
  }
}

void TraceWriter::close() {
  if (file_ == nullptr) return;
  const bool failed = std::fflush(file_) != 0 || std::ferror(file_) != 0;
  std::fclose(file_);
  file_ = nullptr;
  if (failed) throw std::runtime_error("cannot write trace file " + path_);
}

}  // namespace edwards
