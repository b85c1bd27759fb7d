// Fuzz target: raw request bytes (request line, headers, body; one request or several
// pipelined) through lfdemd's whole request handling: the connection guard and its framing
// check, httplib's parser, the real route table and handlers over a real job store (SQLite in
// a temporary directory; no executor, so submitted jobs stay queued), the error, exception and
// logging hooks, and the JSON serialisation of every reply. An exception escaping any of them,
// or a sanitizer report, is a crash.
//
// Each input is written into one end of a socketpair, which is then shut for writing, and the
// other end is served as an accepted connection on this thread; the replies are read away.
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "daemon/http_settings.hpp"
#include "http/connection_guard.hpp"
#include "lfdem/server/control_board.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/metrics.hpp"
#include "lfdem/server/options.hpp"
#include "lfdem/server/routes.hpp"
#include "lfdem/store/env.hpp"
#include "lfdem/store/job_store.hpp"
#include "lfdem/store/layout.hpp"

namespace {

using namespace lfdem;

struct World {
  std::string dir;
  std::shared_ptr<store::Env> env;
  std::unique_ptr<store::JobStore> store;
  server::ControlBoard board;
  server::Counters counters;
  std::unique_ptr<server::JobService> service;
  std::unique_ptr<server::GuardedServer<httplib::Server>> http;

  World() {
    const char* base = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
    std::string templ = std::string(base) + "/lfdem-fuzz-http-XXXXXX";
    if (!mkdtemp(templ.data())) std::abort();
    dir = templ;
    env = store::make_posix_env();
    auto st = store::JobStore::open(store::database_path(dir), env);
    if (!st.ok()) std::abort();
    store = std::move(st).value();
    service = std::make_unique<server::JobService>(*store, env, dir, board, counters);
    server::ServerOptions o;
    o.data_dir = dir;
    o.read_timeout_s = 1;
    // No waiting for a writable socket: a reply that does not fit the socket buffer ends the
    // connection, as a client that stops reading would.
    o.write_timeout_s = 0;
    http = std::make_unique<server::GuardedServer<httplib::Server>>(
        server::guard_settings(o, [](const std::string&) {}));
    server::configure_http(*http, o);
    server::RouteConfig rc;
    rc.version = "fuzz";
    rc.max_body_bytes = o.max_body_bytes;
    server::install_routes(*http, *service, board, counters, rc);
    // Bound (never listening): the guard serves while the server counts as running.
    if (http->bind_to_any_port("127.0.0.1") <= 0) std::abort();
  }
  ~World() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

World& world() {
  static World w;
  return w;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  World& w = world();
  int fds[2];
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) return 0;
  const int buf = 1 << 20;
  setsockopt(fds[0], SOL_SOCKET, SO_SNDBUF, &buf, sizeof buf);
  setsockopt(fds[1], SOL_SOCKET, SO_SNDBUF, &buf, sizeof buf);
  size_t off = 0;
  while (off < size) {
    const ssize_t n = send(fds[0], data + off, size - off, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n <= 0) break;
    off += static_cast<size_t>(n);
  }
  shutdown(fds[0], SHUT_WR);
  w.http->serve_socket(fds[1]);  // closes fds[1]
  char sink[65536];
  while (recv(fds[0], sink, sizeof sink, MSG_DONTWAIT) > 0) {
  }
  close(fds[0]);
  return 0;
}
