#include "thread_team.hpp"

#include <chrono>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define LFDEM_PAUSE() _mm_pause()
#else
#define LFDEM_PAUSE() std::this_thread::yield()
#endif

namespace lfdem::detail {

ThreadTeam::ThreadTeam(int threads) : members_(threads < 1 ? 1 : threads) {
  workers_.reserve(members_ - 1);
  for (int k = 1; k < members_; ++k) workers_.emplace_back([this, k] { member(k); });
}

ThreadTeam::~ThreadTeam() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
  }
  start_.notify_all();
  for (std::thread& t : workers_) t.join();
}

template <class Done>
bool ThreadTeam::spin(Done done) {
  using Clock = std::chrono::steady_clock;
  const auto until = Clock::now() + std::chrono::duration<double>(kSpinSeconds);
  for (;;) {
    for (int k = 0; k < 64; ++k) {
      if (done()) return true;
      LFDEM_PAUSE();
    }
    if (Clock::now() >= until) return done();
  }
}

void ThreadTeam::run(int tasks, const std::function<void(int)>& f) {
  const int members = members_;
  if (members == 1 || tasks <= 1) {
    for (int t = 0; t < tasks; ++t) f(t);
    return;
  }
  job_ = &f;
  tasks_ = tasks;
  pending_.store(static_cast<int>(workers_.size()));
  // Publishes job_ and tasks_ with the generation. A member that went to sleep before this
  // increment is seen in sleeping_ (both sequentially consistent): it either is counted there
  // and gets the notification, or counted itself after the increment and sees it when it checks
  // the generation again under the mutex.
  generation_.fetch_add(1);
  if (sleeping_.load() > 0) {
    const std::lock_guard<std::mutex> lock(mutex_);
    start_.notify_all();
  }
  for (int t = 0; t < tasks; t += members) f(t);
  if (!spin([this] { return pending_.load(std::memory_order_acquire) == 0; })) {
    std::unique_lock<std::mutex> lock(mutex_);
    caller_sleeping_.store(true);
    done_.wait(lock, [this] { return pending_.load() == 0; });
    caller_sleeping_.store(false);
  }
  job_ = nullptr;
}

void ThreadTeam::member(int index) {
  const int members = members_;
  unsigned long seen = 0;
  for (;;) {
    auto started = [&] { return stop_.load(std::memory_order_relaxed) || generation_.load(std::memory_order_acquire) != seen; };
    if (!spin(started)) {
      std::unique_lock<std::mutex> lock(mutex_);
      sleeping_.fetch_add(1);
      start_.wait(lock, [&] { return stop_.load() || generation_.load() != seen; });
      sleeping_.fetch_sub(1);
    }
    if (stop_.load()) return;
    seen = generation_.load(std::memory_order_acquire);
    const std::function<void(int)>* job = job_;
    const int tasks = tasks_;
    for (int t = index; t < tasks; t += members) (*job)(t);
    // The last member out wakes the caller if it sleeps. The decrement and the check are
    // sequentially consistent with the caller's flag and its check of pending_ under the mutex.
    if (pending_.fetch_sub(1) == 1 && caller_sleeping_.load()) {
      const std::lock_guard<std::mutex> lock(mutex_);
      done_.notify_one();
    }
  }
}

}  // namespace lfdem::detail
