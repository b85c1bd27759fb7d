// One claimed job on a worker thread: the run driver (lfdem/driver/run_driver.hpp) with a host
// whose job record is the SQLite job store, whose stop requests come from the control board
// (pause, cancel, daemon shutdown) and whose progress goes to the store and the board. The job's
// end state is recorded here through the store's transitions (complete, fail, release); pause
// and cancel were recorded by the route that asked for them. The end is recorded after the run
// driver has closed the job's files: a retry or extend may hand the job to another worker at once.
#include <optional>

#include "executors/job_host.hpp"
#include "lfdem/driver/run_driver.hpp"
#include "lfdem/server/spec_bridge.hpp"
#include "lfdem/store/layout.hpp"

namespace lfdem::server {
namespace {

// How the run ended, to record once its driver and files are closed: no other worker may open
// them before (a failed job retried, a completed one extended, at once). None when nothing is
// to be recorded (paused or cancelled while generating: the route recorded it).
struct Ending {
  driver::RunOutcome out;
  bool until = false;
};

Ending failed(std::string why) {
  Ending e;
  e.out.end = driver::RunEnd::kFailed;
  e.out.reason = std::move(why);
  return e;
}

std::optional<Ending> run_job(const store::Job& job, StoreHost& host, RunnerContext& ctx) {
  auto spec = parse_stored_spec(job.spec);
  if (!spec.ok()) return failed(spec.problem().detail);
  auto o = driver::RunOptions::in_job_dir(ctx.env, store::job_dir(ctx.data_dir, job.id), job.spec,
                                          ctx.code_version);
  o.job_id = job.id;
  o.executor = "local";
  o.threads = ctx.threads_per_job;
  o.target_strain = job.progress.target_strain;
  o.previous_wall_seconds = job.progress.wall_seconds;
  driver::RunDriver run(spec.value(), host, o);
  std::string note;
  auto results = driver::open_results_writer(ctx.env, o.checkpoint_dir, job.spec, &note);
  if (!results.ok()) return failed(results.error().message());
  if (!note.empty()) host.log("results repaired: " + note);
  run.add_writer(std::move(results).value());
  if (Status s = run.prepare(); !s.ok()) {
    // Stopped while generating: a shutdown hands the job back; pause and cancel are recorded.
    if (s.error().code == ErrorCode::kInterrupted) {
      if (host.stop_requested() != driver::StopKind::kShutdown) return std::nullopt;
      Ending stopped;
      stopped.out.end = driver::RunEnd::kStopped;
      return stopped;
    }
    return failed(s.message());
  }
  return Ending{run.run(), spec->until.has_value()};
}  // the driver and its writers close their files here, before the caller records the end

}  // namespace

void run_claimed_job(const store::Job& job, const std::string& worker, RunnerContext& ctx) {
  ctx.board->register_job(job.id, worker);
  {
    StoreHost host(job, worker, ctx);
    try {
      if (auto ending = run_job(job, host, ctx)) host.record_end(ending->out, ending->until);
    } catch (const std::exception& e) {
      // Nothing below should throw; if something does, the job must not stay "running".
      host.fail(std::string("internal error: ") + e.what());
    }
  }
  ctx.board->unregister_job(job.id);
}

}  // namespace lfdem::server
