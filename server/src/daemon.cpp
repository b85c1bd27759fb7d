// Wiring of lfdemd: store, workers, HTTP.
#include "lfdem/server/daemon.hpp"

#include <fcntl.h>
#include <httplib.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "lfdem/server/control_board.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/metrics.hpp"
#include "lfdem/server/routes.hpp"
#include "lfdem/server/spec_bridge.hpp"
#include "lfdem/server/worker_pool.hpp"
#include "lfdem/store/env.hpp"
#include "lfdem/store/job_store.hpp"
#include "lfdem/store/layout.hpp"

#ifndef LFDEM_VERSION
#define LFDEM_VERSION "0.0.0"
#endif

namespace lfdem::server {

std::string code_version() { return LFDEM_VERSION; }

Daemon::Daemon(ServerOptions options, LogFn log)
    : options_(std::move(options)), log_(std::move(log)) {}

Daemon::~Daemon() {
  stop();
  if (lock_fd_ >= 0) close(lock_fd_);
}

Outcome<std::unique_ptr<Daemon>> Daemon::create(const ServerOptions& options, LogFn log) {
  std::unique_ptr<Daemon> d(new Daemon(options, std::move(log)));
  if (!options.token_file.empty()) {
    std::string error;
    if (!read_token_file(options.token_file, d->token_, error))
      return Problem::internal(error);
  }
  if (!options.config_root.empty()) {
    std::error_code ec;
    const auto root = std::filesystem::canonical(options.config_root, ec);
    if (ec || !std::filesystem::is_directory(root, ec))
      return Problem::internal("--config-root " + options.config_root +
                               " is not a directory" + (ec ? ": " + ec.message() : ""));
    set_configuration_root(root.string());
  } else {
    set_configuration_root("");
  }
  d->env_ = store::make_posix_env();
  store::Status made = d->env_->create_dirs(options.data_dir);
  if (!made.ok()) return Problem::internal("cannot create data dir: " + made.to_string());
  const std::string lock_path = store::join_path(options.data_dir, "lfdemd.lock");
  d->lock_fd_ = open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0640);
  if (d->lock_fd_ < 0)
    return Problem::internal("cannot open " + lock_path + ": " + std::strerror(errno));
  if (flock(d->lock_fd_, LOCK_EX | LOCK_NB) != 0)
    return Problem::conflict("another lfdemd is already using the data directory " +
                             options.data_dir);
  auto st = store::JobStore::open(store::database_path(options.data_dir), d->env_);
  if (!st.ok()) return Problem::internal("cannot open job store: " + st.status().to_string());
  d->store_ = std::move(st).value();
  d->board_ = std::make_unique<ControlBoard>();
  d->counters_ = std::make_unique<Counters>();
  d->service_ = std::make_unique<JobService>(*d->store_, d->env_, options.data_dir, *d->board_,
                                             *d->counters_);
  return d;
}

Done Daemon::start() {
  auto orphans = store_->requeue_orphans();
  if (!orphans.ok()) return Problem::internal("requeue: " + orphans.status().to_string());
  for (const auto& id : orphans.value()) log_("requeued job " + id + " left running");

  RunnerContext ctx;
  ctx.store = store_.get();
  ctx.env = env_;
  ctx.data_dir = options_.data_dir;
  ctx.board = board_.get();
  ctx.counters = counters_.get();
  ctx.progress_interval_s = options_.progress_interval_s;
  ctx.code_version = code_version();
  ctx.log = log_;
  workers_ = std::make_unique<WorkerPool>(ctx, options_.workers);

  http_ = std::make_unique<httplib::Server>();
  const int threads = options_.http_threads;
  http_->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  http_->set_payload_max_length(options_.max_body_bytes);
  http_->set_read_timeout(options_.read_timeout_s, 0);
  http_->set_write_timeout(options_.write_timeout_s, 0);
  http_->set_keep_alive_timeout(5);
  http_->set_keep_alive_max_count(1000);
  http_->set_tcp_nodelay(true);
  RouteConfig rc;
  rc.token = token_;
  rc.max_watchers = options_.max_watchers;
  rc.event_interval_s = options_.event_interval_s;
  rc.workers = options_.workers;
  rc.version = code_version();
  install_routes(*http_, *service_, *board_, *counters_, rc);

  if (options_.port == 0) {
    port_ = http_->bind_to_any_port(options_.host);
    if (port_ <= 0) return Problem::internal("cannot bind " + options_.host);
  } else {
    if (!http_->bind_to_port(options_.host, options_.port))
      return Problem::internal("cannot bind " + options_.host + ":" +
                               std::to_string(options_.port));
    port_ = options_.port;
  }
  workers_->start();
  http_thread_ = std::thread([this] { http_->listen_after_bind(); });
  if (!options_.port_file.empty()) {
    // Written after binding, renamed into place so a reader never sees a partial number.
    const std::string tmp = options_.port_file + ".tmp";
    { std::ofstream(tmp) << port_ << "\n"; }
    std::rename(tmp.c_str(), options_.port_file.c_str());
  }
  log_("lfdemd " + code_version() + " listening on " + options_.host + ":" +
       std::to_string(port_) + " with " + std::to_string(options_.workers) + " worker(s), data " +
       options_.data_dir + (token_.empty() ? "" : ", token required for mutating routes"));
  return done();
}

void Daemon::stop() {
  if (stopped_) return;
  stopped_ = true;
  // Workers first: they checkpoint and requeue their jobs while /healthz still answers.
  if (workers_) workers_->stop_and_join();
  if (board_) board_->stop();
  if (http_) http_->stop();
  if (http_thread_.joinable()) http_thread_.join();
  log_("lfdemd stopped");
}

}  // namespace lfdem::server
