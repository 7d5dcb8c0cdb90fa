#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <optional>
#include <set>

namespace edwards::server {

// Jobs waiting for a worker, taken by priority (higher first), then age (lower id first).
// In memory only: the store is the truth and rebuilds the queue at start. Thread-safe.
class JobQueue {
 public:
  explicit JobQueue(std::size_t max_queued) : max_queued_(max_queued) {}

  // False when the queue holds max_queued jobs already (the job is not added).
  bool push(std::int64_t id, std::int32_t priority);
  // Adds even to a full queue: jobs found queued in the store at start.
  void push_unbounded(std::int64_t id, std::int32_t priority);
  // Blocks until a job is available or close() was called (then nullopt).
  std::optional<std::int64_t> pop();
  // Removes a waiting job; false if it is not waiting (taken by a worker, or unknown).
  bool remove(std::int64_t id);
  // Wakes every pop() for good: the server is stopping.
  void close();

  std::size_t size() const;
  bool full() const;

 private:
  struct Entry {
    std::int32_t priority;
    std::int64_t id;
    bool operator<(const Entry& o) const {
      return priority != o.priority ? priority > o.priority : id < o.id;
    }
  };

  const std::size_t max_queued_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::set<Entry> entries_;
  bool closed_ = false;
};

}  // namespace edwards::server
