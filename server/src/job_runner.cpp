// Driving one claimed job through the engine: resume or start, advance output point by
// output point, append rows, checkpoint, publish progress, and end in the right state.
//
// Ordering that makes a resume exact: a row is appended (and fsynced by the results log)
// before the checkpoint at its strain is written, and a checkpoint is recorded in the store
// only after its file is committed. On resume the rows are cut back to the checkpoint's
// output_index, so every row after its strain is produced again by the (deterministic)
// engine: no duplicate and no gap.
//
// When the run ends is the stopping rule's (stop_rule.hpp) to say: at the spec's strain, or,
// with "until", at the first row where eta_r has converged or at max_strain (the engine's
// target). The rule is fed every appended row and, after a resume, the rows kept, so a resumed
// run stops at the same row as an uninterrupted one. A job that stops early is completed with
// progress.target_strain left as planned (max_strain); its document's fraction is then 1.
//
// A from_job run without a checkpoint of its own starts from its parent's pinned checkpoint
// (from_job.hpp) through restart_from, with its own strain, rows and MSD from 0.
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "lfdem/server/from_job.hpp"
#include "lfdem/server/spec_bridge.hpp"
#include "lfdem/server/stopping.hpp"
#include "lfdem/server/worker_pool.hpp"
#include "lfdem/simulation.hpp"
#include "lfdem/store/checkpoint.hpp"
#include "lfdem/store/layout.hpp"
#include "lfdem/store/results_file.hpp"

namespace lfdem::server {
namespace {

using Clock = std::chrono::steady_clock;

class JobDriver {
 public:
  JobDriver(const store::Job& job, std::string worker, RunnerContext& ctx)
      : job_(job), worker_(std::move(worker)), ctx_(ctx),
        dir_(store::job_dir(ctx.data_dir, job.id)) {}

  void run();

 private:
  // Returns an empty string when ready to loop, otherwise why the job failed.
  std::string prepare();
  // Builds the engine at the run's start (its configuration, or its parent's state) and
  // writes the strain-0 row; empty string or why not.
  std::string start_fresh();
  void loop();
  bool checkpoint();
  void publish(bool force);
  store::Progress progress_now() const;
  // A write the run cannot go on without failed (the final checkpoint, the completion): the
  // job goes back to the queue with the reason, to resume from its last recorded checkpoint.
  void requeue(const std::string& why);
  // A store call refused the worker's update: see what happened to the job and act.
  void lost_job();
  void fail(const std::string& why);
  void log(const std::string& m) { ctx_.log("job " + job_.id + ": " + m); }
  double wall_seconds() const {
    return base_wall_ + std::chrono::duration<double>(Clock::now() - started_).count();
  }

  store::Job job_;
  std::string worker_;
  RunnerContext& ctx_;
  std::string dir_;
  RunPlan plan_;
  std::unique_ptr<store::ResultsFile> results_;
  std::unique_ptr<Simulation> sim_;
  std::unique_ptr<analysis::StopTracker> stop_;
  Sample last_{};
  bool have_last_ = false;
  double last_checkpoint_strain_ = -1;
  double next_checkpoint_ = 0;
  Clock::time_point started_ = Clock::now();
  Clock::time_point last_publish_{};
  double base_wall_ = 0;
  double start_strain_ = 0;
  double start_steps_ = 0;
  double target_ = 0;
  bool ended_ = false;  // the job left this worker's hands (state recorded or lost)
};

std::string JobDriver::prepare() {
  auto plan = plan_run(job_.spec);
  if (!plan.ok()) return plan.problem().detail;
  plan_ = plan.value();
  target_ = job_.progress.target_strain > 0 ? job_.progress.target_strain
                                            : plan_.config.target_strain;
  plan_.config.target_strain = target_;
  stop_ = std::make_unique<analysis::StopTracker>(plan_.stop);
  base_wall_ = job_.progress.wall_seconds;

  auto results = store::ResultsFile::open(ctx_.env, dir_, job_.spec);
  if (!results.ok()) return "cannot open the results file: " + results.status().to_string();
  results_ = std::move(results).value();
  const store::ResultsRecovery& rec = results_->recovery();
  if (rec.rows_replayed > 0 || rec.log_bytes_dropped > 0) log("results repaired: " + rec.note);

  store::CheckpointSearch found =
      store::load_latest_good_checkpoint(*ctx_.env, job_.checkpoints, dir_);
  for (const auto& s : found.skipped) {
    ctx_.counters->checkpoints_skipped++;
    log("skipping checkpoint " + s.record.file + ": " + s.why.to_string());
  }
  try {
    if (found.record) {
      sim_ = std::make_unique<Simulation>(plan_.config, found.data->state);
      sim_->set_target_strain(target_);
      // Keep exactly the rows the checkpointed engine had emitted (strain-0 row included);
      // counting rows avoids comparing strains as floating-point numbers.
      const std::uint64_t keep = found.data->state.output_index;
      store::Status t = results_->truncate_rows(keep);
      if (!t.ok()) return "cannot truncate the results after the checkpoint: " + t.to_string();
      if (results_->rows() != keep)
        return "the results hold " + std::to_string(results_->rows()) + " rows but checkpoint " +
               found.record->file + " follows " + std::to_string(keep) +
               ": refusing to resume with a gap";
      last_checkpoint_strain_ = found.record->strain;
      ctx_.counters->resumes++;
      log("resumed from " + found.record->file);
      // The rule sees every row the run has, not only those after the checkpoint.
      auto kept = results_->read();
      if (!kept.ok()) return "cannot read the results back: " + kept.status().to_string();
      restore_stop_tracker(*stop_, kept.value());
    } else {
      if (!job_.checkpoints.empty()) log("no valid checkpoint: starting from strain 0");
      if (std::string why = start_fresh(); !why.empty()) return why;
    }
  } catch (const std::exception& e) {
    return e.what();
  }
  start_strain_ = sim_->strain();
  const double every = plan_.checkpoint_every_strain;
  next_checkpoint_ = (std::floor(start_strain_ / every + 1e-9) + 1) * every;
  return {};
}

std::string JobDriver::start_fresh() {
  if (plan_.configuration.kind == ConfigurationSource::Kind::FromJob) {
    // The pinned checkpoint stays valid even if the parent was extended since submission.
    auto parent = load_parent_state(*ctx_.store, *ctx_.env, ctx_.data_dir,
                                    plan_.configuration.from_job, plan_.configuration.from_strain,
                                    /*require_completed=*/false);
    if (!parent.ok()) return parent.problem().detail;
    sim_ = std::make_unique<Simulation>(plan_.config,
                                        restart_from(parent->state, plan_.config.seed));
    log("starting from " + parent->job_id + "'s " + parent->file);
  } else {
    auto conf = initial_configuration(job_.spec);
    if (!conf.ok()) return conf.problem().detail;
    sim_ = std::make_unique<Simulation>(plan_.config, conf.value());
  }
  store::Status t = results_->truncate_after(-std::numeric_limits<double>::infinity());
  if (!t.ok()) return "cannot reset the results: " + t.to_string();
  Sample s;
  Status st = sim_->sample_now(s);
  if (!st.ok) return st.message;
  store::Status a = results_->append({s});
  if (!a.ok()) return "cannot append to the results: " + a.to_string();
  ctx_.counters->rows_written++;
  last_ = s;
  have_last_ = true;
  stop_->add(s.strain, s.eta_r);
  return {};
}

bool JobDriver::checkpoint() {
  if (std::fabs(sim_->strain() - last_checkpoint_strain_) < 1e-12) return true;
  auto w = store::write_checkpoint(*ctx_.env, dir_, sim_->export_state(), job_.spec,
                                   ctx_.code_version);
  if (!w.ok()) {
    log("checkpoint failed: " + w.status().to_string());
    return false;
  }
  store::CheckpointRecord rec;
  rec.job_id = job_.id;
  rec.strain = w->strain;
  rec.file = w->file;
  rec.bytes = w->bytes;
  rec.checksum = w->checksum;
  store::Status s = ctx_.store->record_checkpoint(rec);
  if (!s.ok()) {
    log("checkpoint " + w->file + " not recorded: " + s.to_string());
    return false;
  }
  ctx_.counters->checkpoints_written++;
  last_checkpoint_strain_ = w->strain;
  return true;
}

store::Progress JobDriver::progress_now() const {
  const double elapsed = std::chrono::duration<double>(Clock::now() - started_).count();
  store::Progress p;
  p.strain = sim_->strain();
  p.target_strain = target_;
  if (have_last_) p.eta_r = last_.eta_r;
  p.wall_seconds = wall_seconds();
  const double steps = have_last_ ? last_.steps - start_steps_ : 0;
  p.steps_per_second = elapsed > 0 ? steps / elapsed : 0;
  return p;
}

void JobDriver::publish(bool force) {
  const auto now = Clock::now();
  if (!force && std::chrono::duration<double>(now - last_publish_).count() <
                    ctx_.progress_interval_s)
    return;
  last_publish_ = now;
  const double elapsed = std::chrono::duration<double>(now - started_).count();
  const store::Progress p = progress_now();
  ctx_.board->set_rates(job_.id, p.steps_per_second,
                        elapsed > 0 ? (p.strain - start_strain_) / elapsed : 0);
  store::Status s = ctx_.store->update_progress(job_.id, worker_, p);
  if (s.code() == store::ErrorCode::kConflict) lost_job();
}

void JobDriver::lost_job() {
  if (ended_) return;
  ended_ = true;
  auto now = ctx_.store->get(job_.id);
  if (now.ok() && now->state == store::JobState::kPaused) checkpoint();
}

void JobDriver::requeue(const std::string& why) {
  if (ended_) return;
  ended_ = true;
  log("queued again: " + why);
  auto r = ctx_.store->release_with_error(job_.id, worker_, why);
  if (!r.ok()) log("could not queue it again: " + r.status().to_string());
}

void JobDriver::fail(const std::string& why) {
  if (ended_) return;
  ended_ = true;
  log("failed: " + why);
  auto r = ctx_.store->fail(job_.id, worker_, why);
  if (!r.ok()) log("could not record the failure: " + r.status().to_string());
}

void JobDriver::loop() {
  bool first = true;
  while (!ended_ && stop_->decision() == analysis::StopDecision::kContinue &&
         !sim_->finished()) {
    const JobAction action = ctx_.board->requested(job_.id);
    if (action == JobAction::kCancel) {
      ended_ = true;  // the route already recorded cancelled
      return;
    }
    if (action == JobAction::kPause) {
      ended_ = true;  // the route already recorded paused; save where we are
      checkpoint();
      return;
    }
    if (ctx_.board->stopping()) {
      checkpoint();
      publish(true);  // the queued job then shows the strain it will resume from
      ended_ = true;
      auto r = ctx_.store->release(job_.id, worker_);
      if (!r.ok()) log("release on shutdown: " + r.status().to_string());
      return;
    }
    Sample s;
    Status st = sim_->advance(s);
    if (!st.ok) return fail(st.message);
    if (first) {
      // Steps counted by the engine since strain 0; the rate uses this attempt's share.
      start_steps_ = have_last_ ? last_.steps : s.steps;
      first = false;
    }
    store::Status a = results_->append({s});
    if (!a.ok()) return fail("cannot append to the results: " + a.to_string());
    ctx_.counters->rows_written++;
    last_ = s;
    have_last_ = true;
    stop_->add(s.strain, s.eta_r);
    if (s.strain >= next_checkpoint_ - 1e-9) {
      checkpoint();
      const double every = plan_.checkpoint_every_strain;
      next_checkpoint_ = (std::floor(s.strain / every + 1e-9) + 1) * every;
    }
    publish(false);
  }
  if (ended_) return;
  if (plan_.stop.until)
    log(std::string("stopped: ") + analysis::stop_decision_name(stop_->decision()) +
        " at strain " + std::to_string(sim_->strain()));
  // Finished: the last checkpoint lets an extend (or a from_job run) continue from the end.
  // A job is completed only with its final state recorded (the store checks it).
  if (!checkpoint()) return requeue("the final checkpoint could not be written or recorded");
  publish(true);
  if (ended_) return;
  ended_ = true;
  auto r = ctx_.store->complete(job_.id, worker_, progress_now());
  if (!r.ok()) {
    ended_ = false;
    if (r.status().code() == store::ErrorCode::kConflict) return lost_job();
    requeue("could not record the completion: " + r.status().to_string());
  }
}

void JobDriver::run() {
  const std::string why = prepare();
  if (!why.empty()) return fail(why);
  publish(true);
  loop();
}

}  // namespace

void run_claimed_job(const store::Job& job, const std::string& worker, RunnerContext& ctx) {
  ctx.board->register_job(job.id, worker);
  {
    JobDriver driver(job, worker, ctx);
    try {
      driver.run();
    } catch (const std::exception& e) {
      // Nothing below should throw; if something does, the job must not stay "running".
      auto r = ctx.store->fail(job.id, worker, std::string("internal error: ") + e.what());
      (void)r;
    }
  }
  ctx.board->unregister_job(job.id);
}

}  // namespace lfdem::server
