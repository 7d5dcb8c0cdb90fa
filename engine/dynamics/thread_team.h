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

  // Tickets for dynamic work sharing inside a task: 0, 1, 2, ... across all members until the
  // next reset. Which member takes which ticket varies; a task may use them only where that
  // cannot change results (each ticket's work written to its own place).
  void reset_tickets() { ticket_.store(0, std::memory_order_relaxed); }
  std::size_t next_ticket() { return ticket_.fetch_add(1, std::memory_order_relaxed); }

 private:
  void work(int member);

  std::vector<std::thread> workers_;
  const std::function<void(int)>* task_ = nullptr;
  std::atomic<std::uint32_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> quit_{false};
  std::atomic<std::size_t> ticket_{0};
};

// The half-open range [begin, end) of `count` items that member `m` of `members` owns: equal
// contiguous shares, the same for every run.
struct IndexRange {
  std::size_t begin = 0;
  std::size_t end = 0;
};
inline IndexRange share(std::size_t count, int m, int members) {
  const std::size_t k = static_cast<std::size_t>(members);
  const std::size_t i = static_cast<std::size_t>(m);
  return {count * i / k, count * (i + 1) / k};
}

}  // namespace edwards
