// Wiring of lfdemd: store, workers, HTTP.
#include "lfdem/server/daemon.hpp"

#include <fcntl.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <httplib.h>
#include <sys/file.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "daemon/http_settings.hpp"
#include "http/connection_guard.hpp"
#include "http/connection_pool.hpp"
#include "lfdem/server/control_board.hpp"
#include "lfdem/server/executor.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/metrics.hpp"
#include "lfdem/server/routes.hpp"
#include "lfdem/server/spec_bridge.hpp"
#include "lfdem/server/study_service.hpp"
#include "lfdem/server/worker_pool.hpp"
#include "lfdem/store/env.hpp"
#include "lfdem/store/job_store.hpp"
#include "lfdem/store/layout.hpp"
#include "sweeps/sweep_chain.hpp"

#include "lfdem/build_info.hpp"

namespace lfdem::server {

namespace {

void release_free_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

constexpr std::chrono::seconds kTrimInterval{2};

// Pending connections the kernel queues before accept (httplib's own is 5).
constexpr int kListenBacklog = 512;

// The listening socket's options: SO_REUSEADDR only (a restart may bind over TIME_WAIT), and
// never SO_REUSEPORT, which httplib sets by default and which lets a second daemon bind the
// same port and take half the connections.
void listen_socket_options(socket_t sock) {
  int yes = 1;
  setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
}

// Why host:port cannot be bound, in words: httplib only says that it failed, so bind a plain
// socket there the same way (SO_REUSEADDR) and read errno.
std::string bind_reason(const std::string& host, int port) {
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0 || !found)
    return "no such address (" + host + " does not resolve)";
  int err = 0;
  const int fd = ::socket(found->ai_family, found->ai_socktype, found->ai_protocol);
  if (fd < 0) {
    err = errno;
  } else {
    int yes = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    if (::bind(fd, found->ai_addr, found->ai_addrlen) != 0) err = errno;
    ::close(fd);
  }
  freeaddrinfo(found);
  switch (err) {
    case EADDRINUSE:
      return "address in use (another program listens there: stop it, or pick another --listen "
             "port; port 0 takes a free one)";
    case EACCES:
      return "no permission (ports below 1024 need root: use a port above 1024)";
    case EADDRNOTAVAIL:
      return "address not available (" + host + " is not an address of this machine)";
    case 0:
      return "the bind failed, then worked on a second try: start lfdemd again";
    default:
      return std::strerror(err);
  }
}

}  // namespace

std::string code_version() { return build::kCodeVersion; }

nlohmann::json build_document() {
  return nlohmann::json{{"version", build::kVersion},
                        {"git", build::kGit},
                        {"build_type", build::kBuildType},
                        {"compiler", build::kCompiler}};
}

std::string version_line() { return build::version_line("lfdemd"); }

namespace {
// The lfdem binary next to this lfdemd (both land in the build directory and in bin/), else
// "lfdem" for PATH.
std::string default_worker_command() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n > 0) {
    std::string self(buf, static_cast<std::size_t>(n));
    const std::string candidate = self.substr(0, self.rfind('/') + 1) + "lfdem";
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "lfdem";
}
}  // namespace

Daemon::Daemon(ServerOptions options, LogFn log)
    : options_(std::move(options)), log_(std::move(log)) {}

Daemon::~Daemon() {
  stop();
  if (lock_fd_ >= 0) close(lock_fd_);
}

Outcome<std::unique_ptr<Daemon>> Daemon::create(const ServerOptions& options, LogFn log) {
  std::unique_ptr<Daemon> d(new Daemon(options, std::move(log)));
  if (!options.token_file.empty()) {
    std::string error, warning;
    if (!read_token_file(options.token_file, d->token_, error, &warning))
      return Problem::internal(error);
    if (!warning.empty()) d->log_(warning);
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
  RunnerContext ctx;
  ctx.store = store_.get();
  ctx.env = env_;
  ctx.data_dir = options_.data_dir;
  ctx.board = board_.get();
  ctx.counters = counters_.get();
  ctx.progress_interval_s = options_.progress_interval_s;
  ctx.code_version = code_version();
  ctx.threads_per_job = options_.threads_per_job;
  ctx.log = log_;
  if (options_.executor == "slurm") {
    SlurmOptions so = options_.slurm;
    if (so.worker_command.empty()) so.worker_command = default_worker_command();
    executor_ = make_slurm_executor(ctx, so);
  } else {
    executor_ = make_local_executor(ctx, options_.workers);
  }
  // Recovery (requeue or adoption) before anything is served; a Slurm that cannot be reached
  // is one clear error here, not a hang.
  if (Done d = executor_->start(); !d.ok()) return d;
  // Chained sweeps and studies: a pass now (links whose predecessor completed, and studies
  // whose runs ended, while the daemon was down), then a few times a second.
  chain_thread_ = std::thread([this] {
    StudyService studies(*service_, *store_, *board_);
    while (!board_->stopping()) {
      advance_chains(*service_, *store_, *board_, log_);
      studies.advance(log_);
      board_->wait_for_stop(std::chrono::milliseconds(250));
    }
  });

  // glibc keeps what a thread frees in that thread's arena: what a burst of request threads
  // freed (the soak: 260 threads at the peak, 20 after), what a worker's run freed when it
  // ended, the largest documents served. Handing the free pages back every kTrimInterval
  // (a trim walks every arena) keeps the resident set that of the memory in use, so that a
  // leak shows as one. Before, the connection pool trimmed when it went idle, and the runs
  // that ended after the requests did kept the soak's resident set 5-12 % above its start.
  trim_thread_ = std::thread([this] {
    while (!board_->stopping()) {
      board_->wait_for_stop(kTrimInterval);
      release_free_memory();
    }
  });

  const GuardSettings guard = guard_settings(options_, log_);
  std::function<int()> listen_fd;
  if (!options_.tls_cert.empty()) {
    auto tls = std::make_unique<GuardedServer<httplib::SSLServer>>(
        guard, options_.tls_cert.c_str(), options_.tls_key.c_str());
    if (!tls->is_valid())
      return Problem::internal("cannot load --tls-cert " + options_.tls_cert + " and --tls-key " +
                               options_.tls_key + " (PEM certificate and matching private key)");
    listen_fd = [p = tls.get()] { return p->listen_fd(); };
    http_ = std::move(tls);
  } else {
    auto plain = std::make_unique<GuardedServer<httplib::Server>>(guard);
    listen_fd = [p = plain.get()] { return p->listen_fd(); };
    http_ = std::move(plain);
  }
  http_->set_socket_options(listen_socket_options);
  const int threads = options_.http_threads;
  const int max_connections = options_.max_connections;
  http_->new_task_queue = [threads, max_connections] {
    return new ConnectionPool(threads, max_connections);
  };
  configure_http(*http_, options_);
  RouteConfig rc;
  rc.token = token_;
  rc.max_watchers = options_.max_watchers;
  rc.event_interval_s = options_.event_interval_s;
  rc.workers = executor_->capacity();
  rc.version = code_version();
  rc.max_body_bytes = options_.max_body_bytes;
  rc.log = log_;
  install_routes(*http_, *service_, *board_, *counters_, rc);

  if (options_.port == 0) {
    port_ = http_->bind_to_any_port(options_.host);
    if (port_ <= 0)
      return Problem::internal("cannot bind " + options_.host + ": " + bind_reason(options_.host, 0));
  } else {
    if (!http_->bind_to_port(options_.host, options_.port))
      return Problem::internal("cannot bind " + options_.host + ":" +
                               std::to_string(options_.port) + ": " +
                               bind_reason(options_.host, options_.port));
    port_ = options_.port;
  }
  // httplib listened with a backlog of 5; listening again on the bound socket raises it.
  if (::listen(listen_fd(), kListenBacklog) != 0)
    return Problem::internal("cannot listen on " + options_.host + ":" + std::to_string(port_));
  http_thread_ = std::thread([this] { http_->listen_after_bind(); });
  if (!options_.port_file.empty()) {
    // Written after binding, renamed into place so a reader never sees a partial number.
    const std::string tmp = options_.port_file + ".tmp";
    { std::ofstream(tmp) << port_ << "\n"; }
    std::rename(tmp.c_str(), options_.port_file.c_str());
  }
  log_("lfdemd " + code_version() + " listening on " + options_.host + ":" +
       std::to_string(port_) + " with " + std::to_string(executor_->capacity()) + " " +
       executor_->name() + " worker(s), data " + options_.data_dir +
       (options_.tls_cert.empty() ? "" : ", https") + (token_.empty() ? "" : ", token required"));
  return done();
}

void Daemon::stop() {
  if (stopped_) return;
  stopped_ = true;
  // Workers first: they checkpoint and requeue their jobs while /healthz still answers.
  if (executor_) executor_->stop();
  if (board_) board_->stop();
  if (chain_thread_.joinable()) chain_thread_.join();
  if (trim_thread_.joinable()) trim_thread_.join();
  if (http_) http_->stop();
  if (http_thread_.joinable()) http_thread_.join();
  log_("lfdemd stopped");
}

}  // namespace lfdem::server
