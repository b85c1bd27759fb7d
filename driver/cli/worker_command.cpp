// lfdem worker --job-dir DIR: run (or resume) one lfdemd job from its directory's files, as a
// Slurm batch script does, through the run driver (lfdem/driver/run_driver.hpp). It never opens
// jobs.db (SQLite is not safe on clusters' network filesystems); lfdemd follows the directory.
//   reads    DIR/spec.json, DIR/ckpt-*.h5, DIR/parent/ckpt-*.h5 (staged_parent.hpp)
//   writes   DIR/results.log + .h5, ckpt-*.h5, snapshots.*, status.json (store/worker_files.hpp)
// SIGTERM or SIGUSR1 (Slurm's cancel, requeue, preemption, --signal=B:USR1@T) make it checkpoint
// at the output point in progress (past the driver's grace: drop it) and exit kExitCheckpointed.
// The signals are taken by a thread in sigwait (no handler).
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <thread>

#include "args.hpp"
#include "commands.hpp"
#include "lfdem/build_info.hpp"
#include "lfdem/driver/run_driver.hpp"
#include "job_dir_host.hpp"
#include "lfdem/store/layout.hpp"
#include "lfdem/store/worker_files.hpp"

namespace lfdem::cli {
namespace {

std::atomic<int> g_signal{0};  // which signal asked the worker to stop (0: none)

sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR1);
  return set;
}

// Takes the signals blocked since main (block_stop_signals), including one already pending.
void watch_signals() {
  static const sigset_t set = stop_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([] {
    for (int sig = 0; sigwait(&set, &sig) == 0;) {
      int none = 0;
      g_signal.compare_exchange_strong(none, sig);
    }
  }).detach();
}

int run_job_dir(const std::string& dir) {
  auto env = store::make_posix_env();
  JobDirHost host(env, dir, [] { return g_signal.load() != 0; });
  auto fail = [&](const std::string& why) {
    host.log("failed: " + why);
    host.status("failed", why);
    return kExitFailed;
  };
  auto text = store::read_job_spec(*env, dir);
  if (!text.ok()) return fail("cannot read the spec: " + text.status().to_string());
  SpecParseOptions opts;
  opts.extra_top_level_keys = {"name", "priority"};
  const Result<RunSpec> spec = parse_run_spec_text(*text, opts);
  if (!spec.ok()) return fail("spec.json: " + spec.error().field + ": " + spec.error().reason);
  auto o = driver::RunOptions::in_job_dir(env, dir, *text, build::kCodeVersion);
  o.executor = "slurm";
  o.job_id = store::job_id_of_dir(dir);
  if (auto prev = store::read_worker_status(*env, dir); prev.ok()) o.previous_wall_seconds = prev->wall_seconds;
  driver::RunDriver run(*spec, host, o);
  if (Status s = run.prepare(); !s.ok()) return fail(s.message());
  std::string note;
  auto results = driver::open_results_writer(env, dir, *text, &note);
  if (!results.ok()) return fail(results.error().message());
  if (!note.empty()) host.log("results repaired: " + note);
  run.add_writer(std::move(results).value());
  const driver::RunOutcome out = run.run();
  switch (out.end) {
    case driver::RunEnd::kCompleted:
      host.status("completed", out.reason);
      return kExitOk;
    case driver::RunEnd::kFailed:
      return fail(out.reason);
    default: {
      const std::string why = std::string("stopped by ") + (g_signal.load() == SIGTERM ? "SIGTERM" : "SIGUSR1");
      host.status("checkpointed", why);
      host.log(why + " at strain " + std::to_string(out.strain));
      return kExitCheckpointed;
    }
  }
}

}  // namespace

void block_stop_signals() {
  const sigset_t set = stop_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

int worker_command(const std::vector<std::string>& args) {
  std::string dir;
  CLI::App app("Run or resume the lfdemd job in DIR, as a Slurm batch script does. Exit status:\n"
               "0 done, 1 the run failed, 2 bad usage, 3 checkpointed on a signal.",
               "lfdem worker");
  app.add_option("--job-dir", dir, "the job's directory (spec.json, checkpoints, results)")
      ->required()
      ->check(CLI::Validator([](std::string& v) { return v.empty() ? "must not be empty" : std::string(); }, "DIR"));
  if (const std::optional<int> rc = parse_command_line(app, args)) return *rc;
  watch_signals();
  return run_job_dir(dir);
}

}  // namespace lfdem::cli
