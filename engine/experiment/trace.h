#pragma once

#include <cstdio>
#include <string>

#include "engine/dynamics/world.h"

namespace edwards {

// Writes TRACE.csv (docs/running.md): header `t,id,x,y,angle,vx,vy,omega`, one row per
// body per written step; the angle is cumulative, numbers round-trip.
class TraceWriter {
 public:
  explicit TraceWriter(const std::string& path);
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  void write(const World& world);
  void close();  // flushes and reports a write error as std::runtime_error

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  std::string line_;
};

}  // namespace edwards
