// One claimed job on a worker thread: the run driver (lfdem/driver/run_driver.hpp) with a host
// whose job record is the SQLite job store, whose stop requests come from the control board
// (pause, cancel, daemon shutdown) and whose progress goes to the store and the board. The job's
// end state is recorded here through the store's transitions (complete, fail, release); pause
// and cancel were recorded by the route that asked for them.
#include "job_host.hpp"
#include "lfdem/driver/run_driver.hpp"
#include "lfdem/server/spec_bridge.hpp"
#include "lfdem/store/layout.hpp"

namespace lfdem::server {
namespace {

void run_job(const store::Job& job, StoreHost& host, RunnerContext& ctx) {
  auto spec = parse_stored_spec(job.spec);
  if (!spec.ok()) return host.fail(spec.problem().detail);
  driver::RunOptions o{ctx.env, store::job_dir(ctx.data_dir, job.id), job.spec, ctx.code_version};
  o.job_id = job.id;
  o.executor = "local";
  o.target_strain = job.progress.target_strain;
  o.previous_wall_seconds = job.progress.wall_seconds;
  o.snapshot_dir = o.checkpoint_dir;
  driver::RunDriver run(spec.value(), host, o);
  std::string note;
  auto results = driver::open_results_writer(ctx.env, o.checkpoint_dir, job.spec, &note);
  if (!results.ok()) return host.fail(results.error().message());
  if (!note.empty()) host.log("results repaired: " + note);
  run.add_writer(std::move(results).value());
  if (Status s = run.prepare(); !s.ok()) {
    // Stopped while generating: a shutdown hands the job back; pause and cancel are recorded.
    if (s.error().code == ErrorCode::kInterrupted) {
      driver::RunOutcome stopped;
      stopped.end = driver::RunEnd::kStopped;
      if (host.stop_requested() == driver::StopKind::kShutdown) host.record_end(stopped, false);
      return;
    }
    return host.fail(s.message());
  }
  host.record_end(run.run(), spec->until.has_value());
}

}  // namespace

void run_claimed_job(const store::Job& job, const std::string& worker, RunnerContext& ctx) {
  ctx.board->register_job(job.id, worker);
  {
    StoreHost host(job, worker, ctx);
    try {
      run_job(job, host, ctx);
    } catch (const std::exception& e) {
      // Nothing below should throw; if something does, the job must not stay "running".
      host.fail(std::string("internal error: ") + e.what());
    }
  }
  ctx.board->unregister_job(job.id);
}

}  // namespace lfdem::server
