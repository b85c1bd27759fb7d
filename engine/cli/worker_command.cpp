// lfdem worker --job-dir DIR: run (or resume) one lfdemd job from the files of its directory,
// as a Slurm batch script does on a compute node. It never opens jobs.db (SQLite is not safe on
// the network filesystems clusters share); lfdemd follows it through the directory.
//
//   reads    DIR/spec.json (the canonical spec lfdemd wrote), DIR/ckpt-*.h5
//   writes   DIR/results.log + results.h5 (store::ResultsFile, as the local executor does),
//            DIR/ckpt-*.h5 (store::write_checkpoint), DIR/status.json (store/worker_files.hpp)
//
// It resumes from the newest checkpoint that validates (rows cut back to its output_index, the
// same rule as lfdemd's worker threads), or starts from strain 0. SIGTERM or SIGUSR1 (Slurm's
// cancel/requeue/preemption, and --signal=B:USR1@T before the time limit) make it checkpoint
// after the output point in progress and exit kExitCheckpointed. The signals are taken by a
// thread in sigwait (no handler); the loop reads an atomic.
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "args.hpp"
#include "commands.hpp"
#include "lfdem/analysis/stop_rule.hpp"
#include "lfdem/run_spec.hpp"
#include "lfdem/simulation.hpp"
#include "lfdem/store/checkpoint.hpp"
#include "lfdem/store/results_file.hpp"
#include "lfdem/store/worker_files.hpp"

#ifndef LFDEM_VERSION
#define LFDEM_VERSION "0.0.0"
#endif

namespace lfdem::cli {
namespace {

using Clock = std::chrono::steady_clock;

// Which signal asked the worker to stop (0: none). Written by the sigwait thread only.
struct SignalWatch {
  std::atomic<int> signal{0};
  sigset_t set;
  void start() {
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGUSR1);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread([this] {
      int sig = 0;
      while (sigwait(&set, &sig) == 0) {
        int none = 0;
        signal.compare_exchange_strong(none, sig);
      }
    }).detach();
  }
};

std::string env_text(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

class Worker {
 public:
  explicit Worker(std::string dir) : dir_(std::move(dir)), env_(store::make_posix_env()) {}
  int run(SignalWatch& signals);

 private:
  std::string prepare();  // "" when ready, else why the run cannot go on
  bool checkpoint();
  void status(const std::string& state, const std::string& reason, bool force);
  int fail(const std::string& why) {
    std::fprintf(stderr, "lfdem worker: failed: %s\n", why.c_str());
    status("failed", why, true);
    return kExitFailed;
  }
  double wall() const {
    return base_wall_ + std::chrono::duration<double>(Clock::now() - started_).count();
  }

  std::string dir_;
  std::shared_ptr<store::Env> env_;
  std::string spec_;
  RunConfig config_;
  double every_ = 1;
  std::unique_ptr<store::ResultsFile> results_;
  std::unique_ptr<Simulation> sim_;
  std::unique_ptr<analysis::StopTracker> stop_;
  Sample last_{};
  bool have_last_ = false;
  double last_checkpoint_strain_ = -1;
  std::string last_checkpoint_file_;
  double next_checkpoint_ = 0;
  double base_wall_ = 0;
  double start_steps_ = 0;
  Clock::time_point started_ = Clock::now();
  Clock::time_point last_status_{};
};

std::string Worker::prepare() {
  auto spec = store::read_job_spec(*env_, dir_);
  if (!spec.ok()) return "cannot read the spec: " + spec.status().to_string();
  spec_ = spec.value();
  SpecParseOptions opts;
  opts.extra_top_level_keys = {"name", "priority"};
  auto parsed = parse_run_spec_text(spec_, opts);
  if (!parsed.ok()) return "spec.json: " + parsed.error().field + ": " + parsed.error().reason;
  config_ = parsed->run;
  every_ = parsed->checkpoint_every_strain > 0 ? parsed->checkpoint_every_strain
                                                      : std::numeric_limits<double>::infinity();
  stop_ = std::make_unique<analysis::StopTracker>(parsed->stop_rule());
  if (auto prev = store::read_worker_status(*env_, dir_); prev.ok())
    base_wall_ = prev->wall_seconds;

  auto results = store::ResultsFile::open(env_, dir_, spec_);
  if (!results.ok()) return "cannot open the results: " + results.status().to_string();
  results_ = std::move(results).value();
  auto search = store::load_latest_good_checkpoint_in_dir(*env_, dir_);
  if (!search.ok()) return "cannot list the checkpoints: " + search.status().to_string();
  const store::CheckpointSearch& found = *search;
  for (const auto& s : found.skipped)
    std::fprintf(stderr, "lfdem worker: skipping %s: %s\n", s.record.file.c_str(),
                 s.why.to_string().c_str());
  try {
    if (found.record) {
      sim_ = std::make_unique<Simulation>(config_, found.data->state);
      sim_->set_target_strain(config_.target_strain);
      const std::uint64_t keep = found.data->state.output_index;
      if (store::Status t = results_->truncate_rows(keep); !t.ok())
        return "cannot truncate the results: " + t.to_string();
      if (results_->rows() != keep)
        return "the results hold " + std::to_string(results_->rows()) + " rows but " +
               found.record->file + " follows " + std::to_string(keep) + ": refusing a gap";
      last_checkpoint_strain_ = found.record->strain;
      last_checkpoint_file_ = found.record->file;
      auto kept = results_->read();
      if (!kept.ok()) return "cannot read the results: " + kept.status().to_string();
      std::vector<double> strain, eta;
      for (const Sample& s : kept.value()) {
        strain.push_back(s.strain);
        eta.push_back(s.eta_r);
      }
      stop_->restore(std::move(strain), std::move(eta));
      if (!kept->empty()) {
        last_ = kept->back();
        have_last_ = true;
      }
      std::fprintf(stderr, "lfdem worker: resumed from %s\n", found.record->file.c_str());
    } else {
      if (parsed->configuration.kind == ConfigurationSource::Kind::FromJob)
        return "configuration.from_job: lfdem worker cannot read the parent job (no checkpoint "
               "of this job to start from)";
      auto conf = build_configuration(*parsed);
      if (!conf.ok()) return conf.error().field + ": " + conf.error().reason;
      sim_ = std::make_unique<Simulation>(config_, *conf);
      if (store::Status t = results_->truncate_rows(0); !t.ok())
        return "cannot reset the results: " + t.to_string();
      Sample s;
      if (Status st = sim_->sample_now(s); !st.ok) return st.message;
      if (store::Status a = results_->append({s}); !a.ok())
        return "cannot append to the results: " + a.to_string();
      last_ = s;
      have_last_ = true;
      stop_->add(s.strain, s.eta_r);
    }
  } catch (const std::exception& e) {
    return e.what();
  }
  start_steps_ = have_last_ ? last_.steps : 0;
  next_checkpoint_ = (std::floor(sim_->strain() / every_ + 1e-9) + 1) * every_;
  return {};
}

bool Worker::checkpoint() {
  if (std::fabs(sim_->strain() - last_checkpoint_strain_) < 1e-12) return true;
  auto w = store::write_checkpoint(*env_, dir_, sim_->export_state(), spec_, LFDEM_VERSION);
  if (!w.ok()) {
    std::fprintf(stderr, "lfdem worker: checkpoint failed: %s\n", w.status().to_string().c_str());
    return false;
  }
  last_checkpoint_strain_ = w->strain;
  last_checkpoint_file_ = w->file;
  return true;
}

void Worker::status(const std::string& state, const std::string& reason, bool force) {
  const auto now = Clock::now();
  if (!force && std::chrono::duration<double>(now - last_status_).count() < 1.0) return;
  last_status_ = now;
  store::WorkerStatus st;
  st.state = state;
  st.reason = reason;
  st.strain = sim_ ? sim_->strain() : 0;
  st.target_strain = config_.target_strain;
  if (have_last_) st.eta_r = last_.eta_r;
  st.wall_seconds = wall();
  const double elapsed = std::chrono::duration<double>(now - started_).count();
  st.steps_per_second = elapsed > 0 && have_last_ ? (last_.steps - start_steps_) / elapsed : 0;
  st.rows = results_ ? results_->rows() : 0;
  st.checkpoint = last_checkpoint_file_;
  st.slurm_job_id = env_text("SLURM_JOB_ID");
  st.restart_count = std::atoi(env_text("SLURM_RESTART_COUNT").c_str());
  st.pid = static_cast<long>(getpid());
  char host[256] = "";
  gethostname(host, sizeof host - 1);
  st.host = host;
  store::Status s = store::write_worker_status(*env_, dir_, st);
  if (!s.ok()) std::fprintf(stderr, "lfdem worker: status: %s\n", s.to_string().c_str());
}

int Worker::run(SignalWatch& signals) {
  if (std::string why = prepare(); !why.empty()) return fail(why);
  status("running", "", true);
  while (stop_->decision() == analysis::StopDecision::kContinue && !sim_->finished()) {
    if (const int sig = signals.signal.load(); sig != 0) {
      const std::string why = std::string("stopped by ") + (sig == SIGTERM ? "SIGTERM" : "SIGUSR1");
      if (!checkpoint()) return fail(why + " and the checkpoint failed");
      status("checkpointed", why, true);
      std::fprintf(stderr, "lfdem worker: %s at strain %.6g\n", why.c_str(), sim_->strain());
      return kExitCheckpointed;
    }
    Sample s;
    if (Status st = sim_->advance(s); !st.ok) return fail(st.message);
    if (store::Status a = results_->append({s}); !a.ok())
      return fail("cannot append to the results: " + a.to_string());
    last_ = s;
    have_last_ = true;
    stop_->add(s.strain, s.eta_r);
    if (s.strain >= next_checkpoint_ - 1e-9) {
      checkpoint();
      next_checkpoint_ = (std::floor(s.strain / every_ + 1e-9) + 1) * every_;
    }
    status("running", "", false);
  }
  if (!checkpoint()) return fail("the final checkpoint failed");
  if (store::Status c = results_->close(); !c.ok())
    return fail("cannot close the results: " + c.to_string());
  status("completed", analysis::stop_decision_name(stop_->decision()), true);
  return kExitOk;
}

}  // namespace

int worker_command(const std::vector<std::string>& args) {
  std::string dir;
  CLI::App app("Run or resume the lfdemd job in DIR, as a Slurm batch script does. Exit status:\n"
               "0 done, 1 the run failed, 2 bad usage, 3 checkpointed on a signal.",
               "lfdem worker");
  app.add_option("--job-dir", dir, "the job's directory (spec.json, checkpoints, results)")
      ->required()
      ->check(CLI::Validator(
          [](std::string& v) { return v.empty() ? std::string("must not be empty") : std::string(); },
          "DIR"));
  if (const std::optional<int> rc = parse_command_line(app, args)) return *rc;
  SignalWatch signals;
  signals.start();
  Worker w(dir);
  return w.run(signals);
}

}  // namespace lfdem::cli
