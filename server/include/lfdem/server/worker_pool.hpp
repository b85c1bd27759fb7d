// The simulation workers: a fixed number of threads that claim queued jobs from the JobStore
// and drive each through the engine (job_runner.cpp), writing its time series, progress and
// checkpoints. One job per thread at a time; the store's claim guarantees one thread per job.
//
// WorkerPool is used from one thread (the Daemon): start() once, then stop_and_join() once.
// The RunnerContext it shares with its threads refers to thread-safe objects only.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "lfdem/server/control_board.hpp"
#include "lfdem/server/metrics.hpp"
#include "lfdem/store/env.hpp"
#include "lfdem/store/job_store.hpp"

namespace lfdem::server {

struct RunnerContext {
  store::JobStore* store = nullptr;
  std::shared_ptr<store::Env> env;
  std::string data_dir;
  ControlBoard* board = nullptr;
  Counters* counters = nullptr;
  double progress_interval_s = 0.5;  // minimum wall time between progress writes
  std::string code_version;
  int threads_per_job = 1;  // engine threads of each job (lfdemd --threads-per-job)
  std::function<void(const std::string&)> log;  // thread-safe sink for diagnostics
};

// Runs one job that `worker` has just claimed, until it completes, fails, is paused or
// cancelled, or the daemon stops (then it is checkpointed and handed back to the queue).
// Every outcome is recorded in the store; nothing is thrown.
void run_claimed_job(const store::Job& job, const std::string& worker, RunnerContext& ctx);

class WorkerPool {
 public:
  WorkerPool(RunnerContext ctx, int workers);
  ~WorkerPool();  // stop_and_join() if still running
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void start();
  // Asks the board to stop (running jobs checkpoint and go back to queued) and joins.
  void stop_and_join();
  int size() const { return workers_; }

 private:
  void loop(int index);

  RunnerContext ctx_;
  int workers_;
  std::vector<std::thread> threads_;
};

}  // namespace lfdem::server
