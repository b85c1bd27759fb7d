// lfdem worker --job-dir DIR: run (or resume) one lfdemd job from the files of its directory,
// as a Slurm batch script does on a compute node, through the run driver
// (lfdem/driver/run_driver.hpp). It never opens jobs.db (SQLite is not safe on the network
// filesystems clusters share); lfdemd follows it through the directory:
//
//   reads    DIR/spec.json, DIR/ckpt-*.h5, DIR/parent/ckpt-*.h5 (a from_job run's parent state,
//            staged by lfdemd: lfdem/driver/staged_parent.hpp)
//   writes   DIR/results.log + results.h5, DIR/ckpt-*.h5, DIR/status.json (store/worker_files.hpp)
//
// SIGTERM or SIGUSR1 (Slurm's cancel/requeue/preemption, and --signal=B:USR1@T before the time
// limit) make it checkpoint at the output point in progress (or, past the driver's grace, drop
// it) and exit kExitCheckpointed. The signals are taken by a thread in sigwait (no handler).
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "args.hpp"
#include "commands.hpp"
#include "lfdem/driver/run_driver.hpp"
#include "lfdem/driver/staged_parent.hpp"
#include "lfdem/store/worker_files.hpp"

namespace lfdem::cli {
namespace {

std::atomic<int> g_signal{0};  // which signal asked the worker to stop (0: none)

void watch_signals() {
  static sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR1);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([] {
    for (int sig = 0; sigwait(&set, &sig) == 0;) {
      int none = 0;
      g_signal.compare_exchange_strong(none, sig);
    }
  }).detach();
}

class JobDirHost final : public driver::RunHost {
 public:
  JobDirHost(std::shared_ptr<store::Env> env, std::string dir) : env_(std::move(env)), dir_(std::move(dir)) {}
  Result<store::CheckpointSearch> find_checkpoint() override {
    auto found = store::load_latest_good_checkpoint_in_dir(*env_, dir_);
    if (!found.ok()) return Error::io("cannot list the checkpoints: " + found.status().to_string());
    return std::move(found).value();
  }
  Result<EngineState> parent_state(const ConfigurationSource&) override {
    return driver::read_staged_parent_state(*env_, dir_);
  }
  Status record_checkpoint(const store::CheckpointWritten&) override { return {}; }  // the file is the record
  void progress(const driver::RunProgress& p, bool force) override {
    const auto now = std::chrono::steady_clock::now();
    last_ = p;
    if (!force && now - written_ < std::chrono::seconds(1)) return;
    written_ = now;
    status("running", "");
  }
  driver::StopKind stop_requested() override {
    return g_signal.load() ? driver::StopKind::kShutdown : driver::StopKind::kNone;
  }
  void log(const std::string& m) override { std::fprintf(stderr, "lfdem worker: %s\n", m.c_str()); }
  void status(const std::string& state, const std::string& reason) {
    store::WorkerStatus st;
    st.state = state;
    st.reason = reason;
    st.strain = last_.strain;
    st.target_strain = last_.target_strain;
    st.eta_r = last_.eta_r;
    st.wall_seconds = last_.wall_seconds;
    st.steps_per_second = last_.steps_per_second;
    st.rows = last_.rows;
    st.checkpoint = last_.checkpoint;
    const char* sid = std::getenv("SLURM_JOB_ID");
    st.slurm_job_id = sid ? sid : "";
    const char* restarts = std::getenv("SLURM_RESTART_COUNT");
    st.restart_count = restarts ? std::atoi(restarts) : 0;
    st.pid = static_cast<long>(getpid());
    char host[256] = "";
    gethostname(host, sizeof host - 1);
    st.host = host;
    if (store::Status s = store::write_worker_status(*env_, dir_, st); !s.ok()) log("status: " + s.to_string());
  }
  driver::RunProgress last_;

 private:
  std::shared_ptr<store::Env> env_;
  std::string dir_;
  std::chrono::steady_clock::time_point written_{};
};

int run_job_dir(const std::string& dir) {
  auto env = store::make_posix_env();
  JobDirHost host(env, dir);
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
  driver::RunOptions o{env, dir, *text, LFDEM_VERSION};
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
