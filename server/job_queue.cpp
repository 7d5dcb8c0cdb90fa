#include "server/job_queue.h"

#include <algorithm>

namespace edwards::server {

bool JobQueue::push(std::int64_t id, std::int32_t priority) {
  {
    std::lock_guard lock(mutex_);
    if (entries_.size() >= max_queued_) return false;
    entries_.insert({priority, id});
  }
  ready_.notify_one();
  return true;
}

void JobQueue::push_unbounded(std::int64_t id, std::int32_t priority) {
  {
    std::lock_guard lock(mutex_);
    entries_.insert({priority, id});
  }
  ready_.notify_one();
}

std::optional<std::int64_t> JobQueue::pop() {
  std::unique_lock lock(mutex_);
  ready_.wait(lock, [this] { return closed_ || !entries_.empty(); });
  if (closed_) return std::nullopt;
  const std::int64_t id = entries_.begin()->id;
  entries_.erase(entries_.begin());
  return id;
}

bool JobQueue::remove(std::int64_t id) {
  std::lock_guard lock(mutex_);
  const auto it =
      std::find_if(entries_.begin(), entries_.end(), [id](const Entry& e) { return e.id == id; });
  if (it == entries_.end()) return false;
  entries_.erase(it);
  return true;
}

void JobQueue::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  ready_.notify_all();
}

std::size_t JobQueue::size() const {
  std::lock_guard lock(mutex_);
  return entries_.size();
}

bool JobQueue::full() const {
  std::lock_guard lock(mutex_);
  return entries_.size() >= max_queued_;
}

}  // namespace edwards::server
