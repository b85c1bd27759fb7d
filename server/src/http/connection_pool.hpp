// The task queue lfdemd gives httplib for its connections. httplib hands each accepted
// connection to the queue for its whole life, including the time its client takes to send the
// request headers, so with a fixed pool a few slow clients hold every thread and /healthz
// stops answering. This pool starts with `base` threads and adds one whenever a connection
// arrives and no thread is idle, up to `max` (--max-connections); beyond that connections wait
// in order. A thread beyond `base` that has been idle for `idle_exit` ends, and is joined by the
// next thread to end, the next enqueue or shutdown, so a burst of clients leaves no threads (and
// no thread stacks) behind. (The memory their requests freed goes back to the system through
// the daemon's periodic trim, not here.)
// enqueue and shutdown are thread-safe.
#pragma once

#include <httplib.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <list>
#include <mutex>
#include <thread>
#include <vector>

namespace lfdem::server {

class ConnectionPool final : public httplib::TaskQueue {
 public:
  // How long a thread beyond `base` waits for a connection before it ends.
  static constexpr std::chrono::milliseconds kIdleExit{5000};

  ConnectionPool(int base, int max, std::chrono::milliseconds idle_exit = kIdleExit);
  ~ConnectionPool() override;
  void enqueue(std::function<void()> fn) override;
  // Runs what is queued, then joins every thread.
  void shutdown() override;

 private:
  void spawn_locked();
  void run();

  const int base_;
  const int max_;
  const std::chrono::milliseconds idle_exit_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> queue_;
  std::list<std::thread> threads_;     // running
  std::vector<std::thread> finished_;  // ended for idleness, not yet joined
  int idle_ = 0;
  bool stopping_ = false;
};

}  // namespace lfdem::server
