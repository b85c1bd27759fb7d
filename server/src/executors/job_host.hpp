// lfdemd's host of the run driver (lfdem/driver/run_host.hpp) for one claimed job: the SQLite
// job store is the job record (checkpoints found and recorded there, progress, the end state
// through the store's transitions), the control board gives pause, cancel and shutdown.
// A store call that refuses the worker's update (kConflict: the job is no longer running under
// this worker) stops the run: checkpointed when the job is open (paused, or already resumed: it
// waits for this worker to let go and resumes from that checkpoint), dropped when it is closed.
// Used by the one worker thread that runs the job; stop_requested() reads the thread-safe board.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include "lfdem/driver/run_driver.hpp"
#include "lfdem/server/from_job.hpp"
#include "lfdem/server/worker_pool.hpp"
#include "lfdem/store/layout.hpp"

namespace lfdem::server {

class StoreHost final : public driver::RunHost {
 public:
  StoreHost(const store::Job& job, std::string worker, RunnerContext& ctx)
      : job_(job), worker_(std::move(worker)), ctx_(ctx) {}

  Result<store::CheckpointSearch> find_checkpoint() override {
    store::CheckpointSearch found = store::load_latest_good_checkpoint(
        *ctx_.env, job_.checkpoints, store::job_dir(ctx_.data_dir, job_.id));
    ctx_.counters->checkpoints_skipped += found.skipped.size();
    if (found.record) ctx_.counters->resumes++;
    else if (!job_.checkpoints.empty()) log("no valid checkpoint: starting from strain 0");
    return found;
  }
  Result<EngineState> parent_state(const ConfigurationSource& src) override {
    // The pinned checkpoint stays valid even if the parent was extended since submission.
    auto parent = load_parent_state(*ctx_.store, *ctx_.env, ctx_.data_dir, src.from_job,
                                    src.from_strain, /*require_completed=*/false);
    if (!parent.ok()) return Error::invalid({}, parent.problem().detail);
    log("starting from " + parent->job_id + "'s " + parent->file);
    return std::move(parent->state);
  }
  Status record_checkpoint(const store::CheckpointWritten& w) override {
    store::CheckpointRecord rec;
    rec.job_id = job_.id;
    rec.strain = w.strain;
    rec.file = w.file;
    rec.bytes = w.bytes;
    rec.checksum = w.checksum;
    if (store::Status s = ctx_.store->record_checkpoint(rec); !s.ok()) return Error::io(s.to_string());
    ctx_.counters->checkpoints_written++;
    return {};
  }
  void progress(const driver::RunProgress& p, bool force) override {
    ctx_.counters->rows_written += p.rows_written - rows_counted_;
    rows_counted_ = p.rows_written;
    // Kept whatever the throttle says: the completion records the final progress.
    last_.strain = p.strain;
    last_.target_strain = p.target_strain;
    last_.eta_r = p.eta_r;
    last_.wall_seconds = p.wall_seconds;
    last_.steps_per_second = p.steps_per_second;
    const auto now = std::chrono::steady_clock::now();
    if (!force && std::chrono::duration<double>(now - published_).count() < ctx_.progress_interval_s)
      return;
    published_ = now;
    ctx_.board->set_rates(job_.id, p.steps_per_second, p.strain_per_second);
    if (ctx_.store->update_progress(job_.id, worker_, last_).code() == store::ErrorCode::kConflict) lost();
  }
  driver::StopKind stop_requested() override {
    if (lost_) return *lost_;
    switch (ctx_.board->requested(job_.id)) {
      case JobAction::kCancel: return driver::StopKind::kCancel;
      case JobAction::kPause: return driver::StopKind::kPause;
      case JobAction::kNone: break;
    }
    return ctx_.board->stopping() ? driver::StopKind::kShutdown : driver::StopKind::kNone;
  }
  void log(const std::string& m) override { ctx_.log("job " + job_.id + ": " + m); }

  // The job's end, through the store's transitions.
  void record_end(const driver::RunOutcome& out, bool until) {
    if (lost_) return;  // someone else holds the job now
    if (out.end == driver::RunEnd::kFailed) return fail(out.reason);
    if (out.end == driver::RunEnd::kStopped) {
      if (auto r = ctx_.store->release(job_.id, worker_); !r.ok()) log("release on shutdown: " + r.status().to_string());
      return;
    }
    if (out.end != driver::RunEnd::kCompleted) return;  // paused, cancelled: the route recorded it
    if (until) log(std::string("stopped: ") + analysis::stop_decision_name(out.decision) + " at strain " + std::to_string(out.strain));
    // The store completes a job only with its final progress and a checkpoint recorded at it;
    // a completion it could not record (a locked or full database) queues the job again, to
    // resume from that checkpoint, rather than leave it running with no worker.
    last_.strain = out.strain;
    auto r = ctx_.store->complete(job_.id, worker_, last_);
    if (r.ok() || r.status().code() == store::ErrorCode::kConflict) return;
    log("queued again: could not record the completion: " + r.status().to_string());
    if (auto q = ctx_.store->release_with_error(job_.id, worker_, "could not record the completion: " + r.status().to_string());
        !q.ok())
      log("could not queue it again: " + q.status().to_string());
  }
  // The one failure path: the reason is recorded on the job.
  void fail(const std::string& why) {
    log("failed: " + why);
    if (auto r = ctx_.store->fail(job_.id, worker_, why); !r.ok())
      log("could not record the failure: " + r.status().to_string());
  }

 private:
  void lost() {
    auto now = ctx_.store->get(job_.id);
    lost_ = now.ok() && !store::is_closed(now->state) ? driver::StopKind::kPause : driver::StopKind::kCancel;
  }

  const store::Job& job_;
  std::string worker_;
  RunnerContext& ctx_;
  std::optional<driver::StopKind> lost_;
  std::uint64_t rows_counted_ = 0;
  store::Progress last_;  // the latest progress the driver reported
  std::chrono::steady_clock::time_point published_{};
};

}  // namespace lfdem::server
