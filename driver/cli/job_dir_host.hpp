// `lfdem worker`'s host of the run driver (lfdem/driver/run_host.hpp): the job directory's
// files are the job record (ckpt-*.h5 found by scanning, a from_job parent staged in parent/,
// status.json for progress and the outcome), and a signal is the one stop request.
#pragma once

#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>

#include "lfdem/driver/run_host.hpp"
#include "lfdem/driver/staged_parent.hpp"
#include "lfdem/store/env.hpp"

namespace lfdem::cli {

class JobDirHost final : public driver::RunHost {
 public:
  JobDirHost(std::shared_ptr<store::Env> env, std::string dir, std::function<bool()> signalled)
      : env_(std::move(env)), dir_(std::move(dir)), signalled_(std::move(signalled)) {}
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
    return signalled_() ? driver::StopKind::kShutdown : driver::StopKind::kNone;
  }
  void log(const std::string& m) override { std::fprintf(stderr, "lfdem worker: %s\n", m.c_str()); }
  // status.json: the run's state, the latest progress and where it runs.
  void status(const std::string& state, const std::string& reason);
  driver::RunProgress last_;

 private:
  std::shared_ptr<store::Env> env_;
  std::string dir_;
  std::function<bool()> signalled_;  // SIGTERM or SIGUSR1 arrived
  std::chrono::steady_clock::time_point written_{};
};

}  // namespace lfdem::cli
