#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

namespace edwards {

// A fixed team of threads that runs one task on every member and waits for all: the parallel
// parts of a world's step. Which member does what is decided by the task, from its member
// index, so results never depend on timing. Members spin briefly between tasks (a step's
// serial parts last microseconds) and then sleep on a futex.
class ThreadTeam {
 public:
  // `size` >= 1 members: the calling thread is member 0, size - 1 threads are started.
  explicit ThreadTeam(int size);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  // Runs task(m) for every member m (member 0 on the calling thread) and returns when all
  // have finished. The task must not throw.
  void run(const std::function<void(int)>& task);

 private:
  void work(int member);

  std::vector<std::thread> workers_;
  const std::function<void(int)>* task_ = nullptr;
  std::atomic<std::uint32_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> quit_{false};
};

// A half-open range [begin, end) of indices.
struct IndexRange {
  std::size_t begin = 0;
  std::size_t end = 0;
};

}  // namespace edwards
