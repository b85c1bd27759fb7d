// ConnectionPool: see connection_pool.hpp.
#include "connection_pool.hpp"

#include <algorithm>

namespace lfdem::server {

ConnectionPool::ConnectionPool(int base, int max) : max_(std::max(base, max)) {
  std::lock_guard<std::mutex> lock(m_);
  for (int i = 0; i < base; ++i) spawn_locked();
}

ConnectionPool::~ConnectionPool() { shutdown(); }

void ConnectionPool::spawn_locked() {
  ++idle_;  // counted idle from the start, so one arrival does not start two threads
  threads_.emplace_back([this] { run(); });
}

void ConnectionPool::enqueue(std::function<void()> fn) {
  std::lock_guard<std::mutex> lock(m_);
  if (stopping_) return;
  queue_.push_back(std::move(fn));
  if (idle_ < static_cast<int>(queue_.size()) && static_cast<int>(threads_.size()) < max_)
    spawn_locked();
  cv_.notify_one();
}

void ConnectionPool::run() {
  std::unique_lock<std::mutex> lock(m_);
  for (;;) {
    cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) break;  // stopping and nothing left
    auto fn = std::move(queue_.front());
    queue_.pop_front();
    --idle_;
    lock.unlock();
    fn();
    lock.lock();
    ++idle_;
  }
  --idle_;
}

void ConnectionPool::shutdown() {
  std::vector<std::thread> threads;
  {
    std::lock_guard<std::mutex> lock(m_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
    threads.swap(threads_);
  }
  cv_.notify_all();
  for (auto& t : threads) t.join();
}

}  // namespace lfdem::server
