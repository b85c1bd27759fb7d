// The slurm executor (executor.hpp): one sbatch per claim, followed through the job directory
// and ONE squeue call per poll interval for all jobs. No sacct (small clusters have no
// accounting database). One thread runs every step below; nothing else touches its maps.
//
// A claim is recorded in jobs.db (state running, owner "slurm", attempts + 1) BEFORE sbatch,
// and the Slurm job is named lfdem-<id>-<attempts>; the Slurm job id is stored as soon as
// sbatch returns it. A daemon killed in between finds the job by that name. Per poll, for each
// running job: record the new checkpoints the worker committed, copy its heartbeat into the
// progress, then
//   status.json of this Slurm job says completed / failed  -> completed / failed
//   the Slurm job is alive in squeue (pending, running, requeued)  -> wait
//   squeue says CANCELLED (scancel from outside)            -> cancelled, with the reason
//   status says checkpointed (time limit signal, preemption) -> queued: a new sbatch resumes it
//   anything else (gone, FAILED, NODE_FAIL, ...)            -> queued again, at most max_lost
//                                                              times, then failed with why
// A job paused or cancelled through the API while its Slurm job lives is "tracked": pause
// sends USR1 to the batch step, waits for the checkpoint, then scancel; cancel is scancel.
// The job stays held by "slurm" (owner, job_states.def) until its Slurm job has left squeue,
// so a job resumed meanwhile is not claimed and submitted again while the old one still runs;
// a restarted daemon picks these holds up from jobs.db (adopt_held).
// When squeue itself fails nothing is decided from absence: the poll is skipped. A Slurm job
// seen ended (or missing) is acted on only when two consecutive polls see it so, because Slurm
// shows a job it is requeueing as FAILED for a moment.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <thread>

#include "lfdem/server/executor.hpp"
#include "lfdem/server/from_job.hpp"
#include "lfdem/server/slurm_commands.hpp"
#include "lfdem/store/checkpoint.hpp"
#include "lfdem/store/layout.hpp"
#include "lfdem/store/worker_files.hpp"

namespace lfdem::server {
namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kOwner = "slurm";
// How long a Slurm job must look ended before lfdemd acts on it (see follow()).
constexpr double kRequeueGraceSeconds = 3.0;

struct Tracked {
  std::string slurm_id;
  bool signalled = false;       // pause: USR1 sent
  bool cancel_sent = false;     // scancel sent
  Clock::time_point signalled_at{};
  int ended_polls = 0;          // consecutive polls that saw the Slurm job not alive
};

class SlurmExecutor : public Executor {
 public:
  SlurmExecutor(RunnerContext ctx, SlurmOptions o) : ctx_(std::move(ctx)), o_(std::move(o)) {
    std::error_code ec;
    data_dir_ = std::filesystem::absolute(ctx_.data_dir, ec).lexically_normal().string();
    if (ec) data_dir_ = ctx_.data_dir;
  }
  ~SlurmExecutor() override { stop(); }
  const char* name() const override { return "slurm"; }
  int capacity() const override { return o_.max_jobs; }
  Done start() override;
  void stop() override {
    stopping_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  void loop();
  void poll();
  void cancel_requested();
  bool squeue(std::vector<SlurmJobEntry>& out);
  void follow(const store::Job& job);
  void follow_tracked(const std::string& id, Tracked& t, bool& erase);
  store::Status adopt_held();
  void sync_files(const store::Job& job, const std::string& slurm_id);
  bool submit(const store::Job& job);
  void scancel(const std::vector<std::string>& extra, const std::string& slurm_id);
  const SlurmJobEntry* by_id(const std::string& id) const {
    auto it = by_id_.find(id);
    return it == by_id_.end() ? nullptr : &it->second;
  }
  void log(const std::string& m) { ctx_.log("slurm: " + m); }

  RunnerContext ctx_;
  SlurmOptions o_;
  std::string data_dir_;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  std::map<std::string, SlurmJobEntry> by_id_, by_name_;
  std::map<std::string, Tracked> tracked_;  // job id -> its live Slurm job
  std::map<std::string, int> lost_;         // job id -> resubmissions after a loss
  double backoff_s_ = 0;
  Clock::time_point next_submit_{};
  std::string last_poll_error_;
};

Done SlurmExecutor::start() {
  ProcessResult v = run_process({"sbatch", "--version"}, o_.command_timeout_s);
  if (v.not_found)
    return Problem::internal(
        "--executor slurm: sbatch is not on PATH (install the Slurm client commands, or use "
        "--executor local)");
  std::vector<SlurmJobEntry> entries;
  ProcessResult q = run_process(squeue_argv(), o_.command_timeout_s);
  ctx_.counters->slurm_squeue_calls++;
  if (q.exit_code != 0)
    return Problem::internal("--executor slurm: cannot reach the Slurm controller: squeue: " +
                             q.one_line());
  if (access(o_.worker_command.c_str(), X_OK) != 0)
    return Problem::internal("--slurm-worker: " + o_.worker_command +
                             " is not an executable file (the lfdem binary)");
  // Jobs a dead local worker pool left running go back to the queue; the Slurm ones are adopted.
  auto orphans = ctx_.store->requeue_orphans(kOwner);
  if (!orphans.ok()) return Problem::internal("requeue: " + orphans.status().to_string());
  for (const auto& id : orphans.value()) log("requeued job " + id + " left running locally");
  if (store::Status s = adopt_held(); !s.ok()) return Problem::internal("adopt: " + s.to_string());
  stopping_ = false;
  thread_ = std::thread([this] { loop(); });
  log("following Slurm jobs every " + std::to_string(o_.poll_seconds) + " s, at most " +
      std::to_string(o_.max_jobs) + " at once, worker " + o_.worker_command);
  return done();
}

// Jobs a previous daemon's executor still held when it stopped (paused or cancelled while
// their Slurm job lived): tracked again, so that the next polls finish the pause (or the
// cancel) and let go once the Slurm job is gone. One without a Slurm job id is let go now.
store::Status SlurmExecutor::adopt_held() {
  store::ListOptions lo;
  lo.limit = 1000;
  for (;;) {
    auto page = ctx_.store->list(lo);
    if (!page.ok()) return page.status();
    for (const store::Job& j : page->jobs) {
      if (j.owner != std::string(kOwner) || j.state == store::JobState::kRunning) continue;
      if (!j.slurm_job_id || j.slurm_job_id->empty()) {
        (void)ctx_.store->let_go(j.id, kOwner);
        continue;
      }
      log("job " + j.id + " (" + store::job_state_name(j.state) + "): following Slurm job " +
          *j.slurm_job_id + " until it ends");
      tracked_[j.id].slurm_id = *j.slurm_job_id;
    }
    if (page->next_cursor.empty()) return {};
    lo.cursor = page->next_cursor;
  }
}

void SlurmExecutor::loop() {
  std::uint64_t acted = ctx_.board->request_count();
  while (!stopping_ && !ctx_.board->stopping()) {
    const std::uint64_t requests = ctx_.board->request_count();
    // A cancel accepted since the last pass: scancel its Slurm job now, before squeue (which
    // can take seconds on a loaded controller) and the rest of the poll.
    if (requests != acted) cancel_requested();
    acted = requests;
    poll();
    // A pause or cancel accepted meanwhile is acted on now (scancel), not at the next poll:
    // a cancelled job held its allocation for up to poll_seconds.
    const auto until = Clock::now() + std::chrono::milliseconds(
                                          static_cast<long>(o_.poll_seconds * 1000));
    while (!stopping_ && !ctx_.board->stopping() && Clock::now() < until &&
           ctx_.board->request_count() == requests)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void SlurmExecutor::cancel_requested() {
  for (auto& [id, t] : tracked_) {
    if (t.cancel_sent || t.slurm_id.empty()) continue;
    auto job = ctx_.store->get(id);
    if (!job.ok() || job->state != store::JobState::kCancelled) continue;
    log("job " + id + " cancelled: scancel " + t.slurm_id);
    scancel({}, t.slurm_id);
    t.cancel_sent = true;
  }
}

bool SlurmExecutor::squeue(std::vector<SlurmJobEntry>& out) {
  ProcessResult q = run_process(squeue_argv(), o_.command_timeout_s);
  ctx_.counters->slurm_squeue_calls++;
  if (q.exit_code != 0) {
    const std::string why = q.one_line();
    if (why != last_poll_error_) log("squeue failed, skipping this poll: " + why);
    last_poll_error_ = why;
    return false;
  }
  if (!last_poll_error_.empty()) log("squeue answers again");
  last_poll_error_.clear();
  out = parse_squeue(q.out);
  return true;
}

void SlurmExecutor::poll() {
  std::vector<SlurmJobEntry> entries;
  if (!squeue(entries)) return;
  by_id_.clear();
  by_name_.clear();
  for (const auto& e : entries) {
    if (!parse_slurm_job_name(e.name)) continue;
    by_id_[e.id] = e;
    // The live one wins when Slurm still lists a finished job of the same name.
    auto it = by_name_.find(e.name);
    if (it == by_name_.end() || slurm_state_alive(e.state)) by_name_[e.name] = e;
  }

  // Running jobs of this executor (every page).
  std::map<std::string, bool> running;
  store::ListOptions lo;
  lo.state = store::JobState::kRunning;
  lo.limit = 1000;
  for (;;) {
    auto page = ctx_.store->list(lo);
    if (!page.ok()) {
      log("cannot list running jobs: " + page.status().to_string());
      return;
    }
    for (const store::Job& j : page->jobs) {
      if (j.owner != std::string(kOwner)) continue;
      running[j.id] = true;
      follow(j);
    }
    if (page->next_cursor.empty()) break;
    lo.cursor = page->next_cursor;
  }
  for (auto it = tracked_.begin(); it != tracked_.end();) {
    bool erase = false;
    if (!running.count(it->first)) follow_tracked(it->first, it->second, erase);
    it = erase ? tracked_.erase(it) : std::next(it);
  }
  // Slurm jobs named by lfdemd that no claim accounts for (a copy from an older attempt, or
  // of a job closed while the daemon was down): cancel them so nothing runs twice.
  for (const auto& [sid, e] : by_id_) {
    if (!slurm_state_alive(e.state)) continue;
    auto name = parse_slurm_job_name(e.name);
    auto t = tracked_.find(name->first);
    if (t != tracked_.end() && t->second.slurm_id == sid) continue;
    auto job = ctx_.store->get(name->first);
    if (!job.ok()) continue;  // not this daemon's job (another data directory)
    log("Slurm job " + sid + " (" + e.name + ") belongs to no claim of job " + name->first +
        ": scancel");
    scancel({}, sid);
  }
  // New submissions.
  if (Clock::now() < next_submit_) return;
  int in_flight = static_cast<int>(tracked_.size());
  while (in_flight < o_.max_jobs && !stopping_) {
    auto claimed = ctx_.store->claim_next(kOwner, "slurm");
    if (!claimed.ok()) {
      log("claim failed: " + claimed.status().to_string());
      return;
    }
    if (!claimed->has_value()) return;
    if (!submit(**claimed)) return;
    ++in_flight;
  }
}

void SlurmExecutor::sync_files(const store::Job& job, const std::string& slurm_id) {
  const std::string dir = store::job_dir(data_dir_, job.id);
  auto found = store::scan_checkpoints(*ctx_.env, dir, job.id);
  if (found.ok()) {
    for (store::CheckpointRecord& rec : found.value()) {
      bool known = false;
      for (const auto& c : job.checkpoints)
        known = known || (c.file == rec.file && c.checksum == rec.checksum);
      if (known) continue;
      // No expected checksum: the scan computed it from these same bytes, so it proves nothing;
      // the file must verify by its own header (a headerless file is refused).
      auto data = store::read_checkpoint(*ctx_.env, store::join_path(dir, rec.file));
      if (!data.ok()) continue;  // not valid (yet): the worker never leaves one half-written
      rec.strain = data->strain;
      if (ctx_.store->record_checkpoint(rec).ok()) ctx_.counters->checkpoints_written++;
    }
  }
  if (job.state != store::JobState::kRunning) return;
  auto st = store::read_worker_status(*ctx_.env, dir);
  if (!st.ok() || st->slurm_job_id != slurm_id) return;
  store::Progress p = job.progress;
  p.strain = st->strain;
  p.eta_r = st->eta_r;
  p.wall_seconds = st->wall_seconds;
  p.steps_per_second = st->steps_per_second;
  (void)ctx_.store->update_progress(job.id, kOwner, p);
}

void SlurmExecutor::follow(const store::Job& job) {
  std::string sid = job.slurm_job_id.value_or("");
  if (sid.empty()) {
    // Claimed, but the daemon died before storing sbatch's answer: look the job up by name.
    auto it = by_name_.find(slurm_job_name(job.id, job.attempts));
    if (it == by_name_.end()) {
      log("job " + job.id + " was claimed but has no Slurm job: queued again");
      (void)ctx_.store->release(job.id, kOwner);
      return;
    }
    sid = it->second.id;
    (void)ctx_.store->set_slurm_job_id(job.id, kOwner, sid);
    log("job " + job.id + ": adopted Slurm job " + sid + " found by name " + it->first);
  }
  if (!tracked_.count(job.id)) log("job " + job.id + ": following Slurm job " + sid);
  Tracked& tracked = tracked_[job.id];
  if (tracked.slurm_id != sid) tracked = Tracked{sid};
  sync_files(job, sid);
  const std::string dir = store::job_dir(data_dir_, job.id);
  auto st = store::read_worker_status(*ctx_.env, dir);
  const bool mine = st.ok() && st->slurm_job_id == sid;
  auto end = [&](const store::Result<store::Job>& r) {
    tracked_.erase(job.id);
    if (!r.ok()) log("job " + job.id + ": " + r.status().to_string());
  };
  if (mine && st->state == "completed") {
    lost_.erase(job.id);
    // The worker's final strain, with the checkpoint sync_files recorded at it.
    store::Progress p = job.progress;
    p.strain = st->strain;
    p.eta_r = st->eta_r;
    p.wall_seconds = st->wall_seconds;
    p.steps_per_second = st->steps_per_second;
    return end(ctx_.store->complete(job.id, kOwner, p));
  }
  if (mine && st->state == "failed") return end(ctx_.store->fail(job.id, kOwner, st->reason));
  const SlurmJobEntry* e = by_id(sid);
  if (e && slurm_state_alive(e->state)) {
    tracked.ended_polls = 0;
    return;
  }
  // A job Slurm is requeueing (scontrol requeue, preemption) shows FAILED or CANCELLED, or is
  // missing, for a moment before it is PENDING again, and on a loaded controller that moment
  // lasts seconds: act only when the polls have agreed for kRequeueGraceSeconds (and at least
  // twice). Two polls at 0.5 s were once too few: the daemon resubmitted a job Slurm was
  // requeueing (SlurmE2E.ScontrolRequeueResumesFromTheCheckpoint under CI load).
  const int needed = std::max(
      2, static_cast<int>(std::ceil(kRequeueGraceSeconds / std::max(o_.poll_seconds, 1e-3))));
  if (++tracked.ended_polls < needed) return;
  const std::string what = "Slurm job " + sid;
  if (e && e->state == "CANCELLED")
    return end(ctx_.store->set_state(job.id, store::JobState::kCancelled, std::string(kOwner),
                                     what + " was cancelled outside lfdemd (scancel)"));
  if (mine && st->state == "checkpointed") {
    log("job " + job.id + ": " + what + " checkpointed (" + st->reason + "): resubmitting");
    return end(ctx_.store->release(job.id, kOwner));
  }
  const std::string how = e ? "ended " + e->state + " (" + e->reason + ")" : "is gone from squeue";
  const int k = ++lost_[job.id];
  if (k <= o_.max_lost) {
    log("job " + job.id + ": " + what + " " + how + " without a completed status: resubmitting");
    return end(ctx_.store->release_with_error(
        job.id, kOwner,
        what + " " + how + " without a completed status; resubmitted from its checkpoint (" +
            std::to_string(k) + " of " + std::to_string(o_.max_lost) + ")"));
  }
  lost_.erase(job.id);
  end(ctx_.store->fail(job.id, kOwner,
                       what + " " + how + " without a completed status, after " +
                           std::to_string(o_.max_lost) + " resubmissions"));
}

void SlurmExecutor::follow_tracked(const std::string& id, Tracked& t, bool& erase) {
  auto job = ctx_.store->get(id);
  const SlurmJobEntry* e = by_id(t.slurm_id);
  if (!job.ok() || !e || !slurm_state_alive(e->state)) {
    if (job.ok()) sync_files(*job, t.slurm_id);  // the pause's checkpoint
    // Its Slurm job is gone: the job may be claimed again (a resume waited for this).
    if (job.ok() && !ctx_.store->let_go(id, kOwner).ok()) return;  // the next poll tries again
    erase = true;
    return;
  }
  // Open (paused, or resumed already and waiting for this Slurm job): finish the pause's
  // checkpoint; closed (cancelled): scancel.
  if (!store::is_closed(job->state) && e->state == "RUNNING") {
    if (!t.signalled) {
      log("job " + id + " paused: USR1 to Slurm job " + t.slurm_id);
      scancel({"--signal=USR1", "--batch"}, t.slurm_id);
      t.signalled = true;
      t.signalled_at = Clock::now();
      return;
    }
    auto st = store::read_worker_status(*ctx_.env, store::job_dir(data_dir_, id));
    const bool saved = st.ok() && st->slurm_job_id == t.slurm_id && st->state == "checkpointed";
    if (!saved && Clock::now() - t.signalled_at < std::chrono::seconds(300)) return;
  }
  if (!t.cancel_sent) {
    log("job " + id + " is " + store::job_state_name(job->state) + ": scancel " + t.slurm_id);
    scancel({}, t.slurm_id);
    t.cancel_sent = true;
  }
}

bool SlurmExecutor::submit(const store::Job& job) {
  if (tracked_.count(job.id)) {
    // Its previous Slurm job is still finishing (a pause's checkpoint): later.
    (void)ctx_.store->release(job.id, kOwner);
    return false;
  }
  const std::string dir = store::job_dir(data_dir_, job.id);
  const std::string script = store::join_path(dir, "slurm-job.sh");
  store::Status s = store::write_job_spec(*ctx_.env, dir, job.spec);
  if (s.ok())
    s = ctx_.env->write_file_atomic(script, "#!/bin/sh\n# written by lfdemd for job " + job.id +
                                                "\nexec '" + o_.worker_command +
                                                "' worker --job-dir '" + dir + "'\n");
  std::string error;
  std::string sid;
  if (s.ok()) {
    // A from_job run's worker cannot read jobs.db: its parent's state goes into its directory.
    const std::string why =
        stage_parent_for_worker(*ctx_.store, *ctx_.env, data_dir_, job, ctx_.code_version);
    if (!why.empty()) {
      log("job " + job.id + ": failed: " + why);
      (void)ctx_.store->fail(job.id, kOwner, why);
      return false;
    }
  }
  if (!s.ok()) {
    error = "cannot write the job's files for sbatch: " + s.to_string();
  } else {
    std::vector<std::string> argv = {"sbatch", "--parsable", "--requeue", "--signal=B:USR1@120",
                                     "--job-name=" + slurm_job_name(job.id, job.attempts),
                                     "--output=" + store::join_path(dir, "slurm-%j.out"), "--open-mode=append",
                                     "--chdir=" + dir};
    if (!o_.partition.empty()) argv.push_back("--partition=" + o_.partition);
    for (auto& w : split_words(o_.sbatch_args)) argv.push_back(w);
    argv.push_back(script);
    ProcessResult r = run_process(argv, o_.command_timeout_s);
    ctx_.counters->slurm_sbatch_calls++;
    sid = parse_sbatch_id(r.out);
    if (r.exit_code != 0 || sid.empty()) error = "sbatch failed: " + r.one_line();
  }
  if (!error.empty()) {
    backoff_s_ = std::min(300.0, backoff_s_ > 0 ? backoff_s_ * 2 : o_.poll_seconds);
    next_submit_ = Clock::now() + std::chrono::milliseconds(static_cast<long>(backoff_s_ * 1000));
    log("job " + job.id + ": " + error + " (retry in " + std::to_string(backoff_s_) + " s)");
    (void)ctx_.store->release_with_error(job.id, kOwner,
                                         error + " (lfdemd retries with backoff)");
    return false;
  }
  backoff_s_ = 0;
  tracked_[job.id].slurm_id = sid;
  if (store::Status r = ctx_.store->set_slurm_job_id(job.id, kOwner, sid); !r.ok())
    log("job " + job.id + ": Slurm job " + sid + " not recorded: " + r.to_string());
  log("job " + job.id + ": submitted as Slurm job " + sid + " (" +
      slurm_job_name(job.id, job.attempts) + ")");
  return true;
}

void SlurmExecutor::scancel(const std::vector<std::string>& extra, const std::string& slurm_id) {
  std::vector<std::string> argv = {"scancel"};
  for (const auto& x : extra) argv.push_back(x);
  argv.push_back(slurm_id);
  ProcessResult r = run_process(argv, o_.command_timeout_s);
  if (r.exit_code != 0) log("scancel " + slurm_id + ": " + r.one_line());
}

}  // namespace

std::unique_ptr<Executor> make_slurm_executor(RunnerContext ctx, SlurmOptions options) {
  return std::make_unique<SlurmExecutor>(std::move(ctx), std::move(options));
}

}  // namespace lfdem::server
