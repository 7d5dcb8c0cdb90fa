#include "engine/dynamics/thread_team.h"

#include <chrono>
#include <stdexcept>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace edwards {

namespace {

inline void relax() {
#if defined(__SSE2__)
  _mm_pause();
#endif
}

// Spins while `value` holds `old`, for about 50 microseconds, then sleeps until it changes.
template <typename T>
void await_change(const std::atomic<T>& value, T old) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(50);
  for (int k = 0; value.load(std::memory_order_acquire) == old; ++k) {
    relax();
    if ((k & 63) == 63 && std::chrono::steady_clock::now() > until) {
      while (value.load(std::memory_order_acquire) == old)
        value.wait(old, std::memory_order_acquire);
      return;
    }
  }
}

}  // namespace

ThreadTeam::ThreadTeam(int size) {
  if (size < 1) throw std::invalid_argument("a thread team needs at least one member");
  workers_.reserve(static_cast<std::size_t>(size - 1));
  for (int m = 1; m < size; ++m) workers_.emplace_back([this, m] { work(m); });
}

ThreadTeam::~ThreadTeam() {
  quit_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ThreadTeam::run(const std::function<void(int)>& task) {
  if (workers_.empty()) {
    task(0);
    return;
  }
  task_ = &task;
  pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  task(0);
  for (int left = pending_.load(std::memory_order_acquire); left != 0;
       left = pending_.load(std::memory_order_acquire)) {
    await_change(pending_, left);
  }
}

void ThreadTeam::work(int member) {
  std::uint32_t seen = 0;
  for (;;) {
    await_change(generation_, seen);
    seen = generation_.load(std::memory_order_acquire);
    if (quit_.load(std::memory_order_acquire)) return;
    (*task_)(member);
    pending_.fetch_sub(1, std::memory_order_acq_rel);
    pending_.notify_one();  // the caller may sleep on any count
  }
}

}  // namespace edwards
