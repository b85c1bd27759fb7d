// ConnectionPool: see connection_pool.hpp.
#include "http/connection_pool.hpp"

#include <algorithm>
#include <exception>

namespace lfdem::server {

ConnectionPool::ConnectionPool(int base, int max, std::chrono::milliseconds idle_exit)
    : base_(base), max_(std::max(base, max)), idle_exit_(idle_exit) {
  std::lock_guard<std::mutex> lock(m_);
  for (int i = 0; i < base; ++i) spawn_locked();
}

ConnectionPool::~ConnectionPool() { shutdown(); }

void ConnectionPool::spawn_locked() {
  ++idle_;  // counted idle from the start, so one arrival does not start two threads
  threads_.emplace_back([this] { run(); });
}

void ConnectionPool::enqueue(std::function<void()> fn) {
  std::vector<std::thread> ended;
  {
    std::lock_guard<std::mutex> lock(m_);
    if (stopping_) return;
    ended.swap(finished_);
    queue_.push_back(std::move(fn));
    if (idle_ < static_cast<int>(queue_.size()) && static_cast<int>(threads_.size()) < max_)
      spawn_locked();
    cv_.notify_one();
  }
  for (auto& t : ended) t.join();  // they have left run(): this is quick
}

void ConnectionPool::run() {
  std::unique_lock<std::mutex> lock(m_);
  for (;;) {
    const bool woken =
        cv_.wait_for(lock, idle_exit_, [this] { return stopping_ || !queue_.empty(); });
    if (!woken) {
      if (static_cast<int>(threads_.size()) <= base_) continue;
      // Idle and beyond the base: this thread ends. It joins the threads that ended before it
      // (they have left run(), so this is quick) and leaves its own handle for the next one,
      // the next enqueue or shutdown. An ended thread's stack stays mapped until it is joined:
      // joined only at the next enqueue, a burst of 256 threads kept 29 MB of stacks resident
      // for as long as no request came.
      std::vector<std::thread> ended;
      ended.swap(finished_);
      const auto self = std::find_if(threads_.begin(), threads_.end(), [](const std::thread& t) {
        return t.get_id() == std::this_thread::get_id();
      });
      if (self != threads_.end()) {
        finished_.push_back(std::move(*self));
        threads_.erase(self);
      }
      --idle_;
      lock.unlock();
      for (auto& t : ended) t.join();
      return;
    }
    if (queue_.empty()) break;  // stopping and nothing left
    auto fn = std::move(queue_.front());
    queue_.pop_front();
    --idle_;
    lock.unlock();
    try {
      fn();
    } catch (...) {
      // ConnectionGuard::serve catches what a request throws; this is the last line, so that
      // nothing reaches std::terminate through a request thread.
    }
    lock.lock();
    ++idle_;
  }
  --idle_;
}

void ConnectionPool::shutdown() {
  std::list<std::thread> threads;
  std::vector<std::thread> ended;
  {
    std::lock_guard<std::mutex> lock(m_);
    if (stopping_ && threads_.empty() && finished_.empty()) return;
    stopping_ = true;
    threads.swap(threads_);
    ended.swap(finished_);
  }
  cv_.notify_all();
  for (auto& t : threads) t.join();
  for (auto& t : ended) t.join();
}

}  // namespace lfdem::server
