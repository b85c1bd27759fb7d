// Worker threads: claim, run, repeat.
#include "lfdem/server/worker_pool.hpp"

#include <unistd.h>

#include <chrono>

namespace lfdem::server {

WorkerPool::WorkerPool(RunnerContext ctx, int workers) : ctx_(std::move(ctx)), workers_(workers) {}

WorkerPool::~WorkerPool() { stop_and_join(); }

void WorkerPool::start() {
  for (int i = 0; i < workers_; ++i) threads_.emplace_back([this, i] { loop(i); });
}

void WorkerPool::stop_and_join() {
  ctx_.board->stop();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
}

void WorkerPool::loop(int index) {
  const std::string worker =
      "w" + std::to_string(index) + "-pid" + std::to_string(static_cast<long>(getpid()));
  RunnerContext ctx = ctx_;
  while (!ctx.board->stopping()) {
    auto claimed = ctx.store->claim_next(worker);
    if (!claimed.ok()) {
      // kBusy after the busy timeout, or an I/O error: report and try again shortly.
      ctx.log("worker " + worker + ": claim failed: " + claimed.status().to_string());
      ctx.board->wait_for_work(std::chrono::milliseconds(500));
      continue;
    }
    if (!claimed.value().has_value()) {
      ctx.board->wait_for_work(std::chrono::milliseconds(250));
      continue;
    }
    run_claimed_job(*claimed.value(), worker, ctx);
  }
}

}  // namespace lfdem::server
