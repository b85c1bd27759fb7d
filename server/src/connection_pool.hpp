// The task queue lfdemd gives httplib for its connections. httplib hands each accepted
// connection to the queue for its whole life, including the time its client takes to send the
// request headers, so with a fixed pool a few slow clients hold every thread and /healthz
// stops answering. This pool starts with `base` threads and adds one whenever a connection
// arrives and no thread is idle, up to `max`; beyond that connections wait in order.
// Threads, once started, stay until shutdown. enqueue and shutdown are thread-safe.
#pragma once

#include <httplib.h>

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace lfdem::server {

class ConnectionPool final : public httplib::TaskQueue {
 public:
  ConnectionPool(int base, int max);
  ~ConnectionPool() override;
  void enqueue(std::function<void()> fn) override;
  // Runs what is queued, then joins every thread.
  void shutdown() override;

 private:
  void spawn_locked();
  void run();

  const int max_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> queue_;
  std::vector<std::thread> threads_;
  int idle_ = 0;
  bool stopping_ = false;
};

}  // namespace lfdem::server
