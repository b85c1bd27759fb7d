// The meeting point of request threads and worker threads for jobs that are running in this
// process: a worker registers the job it runs and reads the action requested for it between
// two output points; a route posts pause/cancel requests and reads the live rate for /metrics.
// Also holds the daemon-wide stop flag and the "work may be available" wake-up.
//
// THREAD-SAFE: one mutex guards the map; the condition variable wakes idle workers.
#pragma once

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <string>

namespace lfdem::server {

enum class JobAction { kNone, kPause, kCancel };

struct LiveJob {
  std::string worker;
  JobAction requested = JobAction::kNone;
  double steps_per_second = 0;   // latest integration rate, 1/s
  double strain_per_second = 0;  // wall-clock rate of the current attempt, 1/s
};

class ControlBoard {
 public:
  void register_job(const std::string& id, const std::string& worker);
  void unregister_job(const std::string& id);
  // Returns false when the job is not running in this process.
  bool request(const std::string& id, JobAction action);
  JobAction requested(const std::string& id) const;
  // How many requests (pause, cancel) were made so far, for any job, running here or not: the
  // slurm executor polls at once when it changes, so a cancel reaches scancel without waiting
  // for the next poll interval.
  std::uint64_t request_count() const;
  void set_rates(const std::string& id, double steps_per_second, double strain_per_second);
  bool live(const std::string& id, LiveJob& out) const;
  double total_steps_per_second() const;
  int running_count() const;

  // Daemon shutdown: workers checkpoint and hand back their jobs; no new claims.
  void stop();
  bool stopping() const;

  // Wakes idle workers (a job was queued). wait_for_work returns after a notify, a stop or
  // the timeout.
  void notify_work();
  void wait_for_work(std::chrono::milliseconds timeout);
  // Returns after a stop or the timeout only (a back-off that a new job must not cut short).
  void wait_for_stop(std::chrono::milliseconds timeout);

 private:
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::string, LiveJob> jobs_;
  bool stopping_ = false;
  std::uint64_t work_generation_ = 0;
  std::uint64_t requests_ = 0;
};

}  // namespace lfdem::server
