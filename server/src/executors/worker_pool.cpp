// Worker threads: claim, run, repeat.
//
// A claim that fails (the disk is full, the database locked past its timeout, an I/O error)
// is retried after an exponential back-off (kFirstBackoff doubling to kMaxBackoff), logged at
// the first failure and then once per doubling: a full disk used to log "claim failed" four
// times a second until it was freed. After each run the worker checks that the job left its
// hands: a runner that could not record how the run ended (the same full disk refuses the
// failure too) leaves it running with no worker, so the worker queues it again with the reason
// as soon as the store takes the write. Then it lets go of the job (JobStore::let_go): a job
// paused or cancelled during the run stayed in this worker's hands until now, so that no other
// worker could claim it (resumed at once) while this one ran on to the pause's checkpoint.
#include "lfdem/server/worker_pool.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>

namespace lfdem::server {
namespace {

constexpr std::chrono::milliseconds kFirstBackoff{250};
constexpr std::chrono::milliseconds kMaxBackoff{30000};

// Exponential back-off with a cap; reset by a success.
class Backoff {
 public:
  // The wait after one more failure; `log` says whether this failure should be reported.
  std::chrono::milliseconds next(bool& log) {
    ++failures_;
    log = delay_ < kMaxBackoff || failures_ % 8 == 1;
    const auto wait = delay_;
    delay_ = std::min(delay_ * 2, kMaxBackoff);
    return wait;
  }
  int failures() const { return failures_; }
  void reset() {
    failures_ = 0;
    delay_ = kFirstBackoff;
  }

 private:
  int failures_ = 0;
  std::chrono::milliseconds delay_ = kFirstBackoff;
};

std::string seconds(std::chrono::milliseconds ms) {
  return std::to_string(ms.count() / 1000.0).substr(0, 5) + " s";
}

// The runner returned: a job still running under this worker was left there because its end
// could not be recorded. Queue it again (it resumes from its last checkpoint), and let go of a
// job the worker still holds in another state (a user paused or cancelled it), retrying until
// the store takes it or the daemon stops (then requeue_orphans at the next start does both).
// One try even when stopping: a shutdown's paused job must not wait for the next start.
void settle(const std::string& id, const std::string& worker, RunnerContext& ctx) {
  Backoff backoff;
  for (bool first = true; first || !ctx.board->stopping(); first = false) {
    auto job = ctx.store->get(id);
    if (job.ok() && job->owner != worker) return;
    if (job.ok() && job->state != store::JobState::kRunning) {
      if (ctx.store->let_go(id, worker).ok()) {
        ctx.board->notify_work();  // a resumed job waited for this
        return;
      }
    } else if (job.ok()) {
      auto r = ctx.store->release_with_error(
          id, worker, "the worker could not record how its run ended (" +
                          job->error.value_or("a write failed") + "): queued again");
      if (r.ok() || r.status().code() == store::ErrorCode::kConflict) {
        ctx.log("job " + id + ": queued again, its run's end could not be recorded");
        return;
      }
    }
    bool log = false;
    const auto wait = backoff.next(log);
    if (log)
      ctx.log("job " + id + ": its run ended, cannot queue it again or let go of it (" +
              (job.ok() ? std::string("the store refused the write") : job.status().to_string()) +
              "); next try in " + seconds(wait));
    ctx.board->wait_for_stop(wait);
  }
}

}  // namespace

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
  Backoff backoff;
  while (!ctx.board->stopping()) {
    auto claimed = ctx.store->claim_next(worker);
    if (!claimed.ok()) {
      bool log = false;
      const auto wait = backoff.next(log);
      if (log)
        ctx.log("worker " + worker + ": claim failed (" + std::to_string(backoff.failures()) +
                " in a row, next try in " + seconds(wait) + "): " + claimed.status().to_string());
      ctx.board->wait_for_stop(wait);
      continue;
    }
    if (backoff.failures() > 0)
      ctx.log("worker " + worker + ": claims again after " + std::to_string(backoff.failures()) +
              " failures");
    backoff.reset();
    if (!claimed.value().has_value()) {
      ctx.board->wait_for_work(std::chrono::milliseconds(250));
      continue;
    }
    const std::string id = claimed.value()->id;
    run_claimed_job(*claimed.value(), worker, ctx);
    settle(id, worker, ctx);
  }
}

}  // namespace lfdem::server
