// lfdemd as an object: owns the job store, the control board, the counters, the worker pool
// and the HTTP server with its thread. main() builds one; tests may build one in-process.
//
// Lifecycle (one thread drives it): create() -> start() -> ... -> stop(). create() takes an
// exclusive lock on the data directory, so a second daemon on the same directory is refused
// (the kernel drops the lock when the process dies, even by kill -9). start() requeues
// the jobs a previous process left running, then starts the workers (which resume them from
// their newest valid checkpoint) and the HTTP listener. stop() makes the workers checkpoint
// their jobs and hand them back to the queue, then stops HTTP. Request handlers and workers
// run on their own threads and touch only thread-safe members.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "lfdem/server/options.hpp"
#include "lfdem/server/problem.hpp"

namespace httplib {
class Server;
}

namespace lfdem::store {
class JobStore;
class Env;
}  // namespace lfdem::store

namespace lfdem::server {

class ControlBoard;
class JobService;
class Executor;
struct Counters;

using LogFn = std::function<void(const std::string&)>;

class Daemon {
 public:
  static Outcome<std::unique_ptr<Daemon>> create(const ServerOptions& options, LogFn log);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Binds the listener (a port of 0 picks a free one), starts workers and serving.
  Done start();
  // Graceful stop; safe to call twice.
  void stop();
  int port() const { return port_; }

 private:
  Daemon(ServerOptions options, LogFn log);

  ServerOptions options_;
  LogFn log_;
  std::string token_;
  std::shared_ptr<store::Env> env_;
  std::unique_ptr<store::JobStore> store_;
  std::unique_ptr<ControlBoard> board_;
  std::unique_ptr<Counters> counters_;
  std::unique_ptr<JobService> service_;
  std::unique_ptr<Executor> executor_;
  std::unique_ptr<httplib::Server> http_;
  std::thread http_thread_;
  std::thread trim_thread_;   // free heap pages back to the system every few seconds
  std::thread chain_thread_;  // chained sweeps' links as their predecessors complete; studies' decisions
  int port_ = 0;
  int lock_fd_ = -1;  // flock on <data-dir>/lfdemd.lock: one daemon per data directory
  bool stopped_ = false;
};

// The code version recorded in checkpoints and every output file and shown by /healthz
// (lfdem/build_info.hpp's kCodeVersion).
std::string code_version();
// GET /v1/version and `lfdemd --version`: {"version", "git", "build_type", "compiler"}.
nlohmann::json build_document();
std::string version_line();

}  // namespace lfdem::server
