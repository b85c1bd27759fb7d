// What every accepted connection of lfdemd passes before and while httplib parses its
// requests: a limit of connections per client address (--max-connections-per-client), a
// deadline for each request's header block (--header-timeout), the framing check of each
// request's head (connection_framing.hpp: bounds, Content-Length, Host), and the last catch of
// anything a request throws.
//
// httplib 0.11 has no hook at accept (set_socket_options applies to the listening socket only)
// and its per-connection loop, Server::process_and_close_socket, is a private virtual. So
// GuardedServer overrides that virtual with ConnectionGuard::serve, its own loop over the
// connection: it takes the address's slot, serves the keep-alive requests through a
// ConnectionStream (plain or TLS) with httplib's protected process_request, and closes the
// socket, so the slot is given back exactly when the connection is gone.
//
// The deadline runs from when a request thread takes the connection (at once after accept
// unless --max-connections are all busy) and again from the end of each response; it stops
// when the headers are parsed, so a long body upload or an event stream is bound only by
// the per-read and per-write timeouts.
//
// A head that fails the framing check is answered with the verdict's status and the connection
// is closed; so is one whose request httplib did not read exactly (a body left unread, a line
// it refused): what follows could only be parsed as a request the client did not mean. An
// exception escaping httplib's request handling (its error path and logger run outside its own
// try) is logged and answered 500 if nothing of the answer went out yet, and closes the
// connection; it never reaches the thread and std::terminate.
//
// ConnectionGuard is thread-safe: serve runs on every request thread at once.
#pragma once

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "http/connection_framing.hpp"

namespace lfdem::server {

class ConnectionStream;

// Open connections per client address (IPv4-mapped IPv6 counted as IPv4). Thread-safe.
class ClientSlots {
 public:
  explicit ClientSlots(int max_per_address) : max_(max_per_address) {}
  // False when `address` holds the maximum already.
  bool take(const std::string& address);
  void give_back(const std::string& address);

 private:
  const int max_;
  std::mutex m_;
  std::unordered_map<std::string, int> open_;
};

// httplib's own settings, as the server was configured (set_read_timeout and so on).
struct ConnectionTimeouts {
  time_t read_s = 0;
  time_t write_s = 0;
  time_t keep_alive_s = 0;
  size_t keep_alive_max = 1;
};

// httplib's Server::process_request, bound to the server.
using ServeRequest = std::function<bool(httplib::Stream&, bool close_connection,
                                        bool& connection_closed,
                                        const std::function<void(httplib::Request&)>& setup)>;

struct GuardSettings {
  int header_timeout_s = 10;      // --header-timeout
  int max_per_client = 32;        // --max-connections-per-client
  FramingRules framing;           // --max-body-bytes, the allowed hosts
  std::function<void(const std::string&)> log;  // one line per escaped exception; may be empty
};

class ConnectionGuard {
 public:
  explicit ConnectionGuard(GuardSettings settings);

  // Serves one accepted connection until it ends and closes it. `tls` null: plain HTTP.
  // `running` turns false when the server stops. Returns the last request's outcome.
  bool serve(socket_t sock, SSL_CTX* tls, const ConnectionTimeouts& timeouts,
             const std::function<bool()>& running, const ServeRequest& process);

 private:
  void refuse(socket_t sock, bool tls);
  // Answers a head that failed the framing check (the stream is closed after it).
  void refuse_framing(ConnectionStream& strm, const FramingVerdict& v);
  // An exception escaped the request: a log line, and a 500 unless part of an answer went out.
  void escaped(ConnectionStream& strm, std::size_t written_before, const char* what);
  void log(const std::string& line) const;

  const std::chrono::seconds header_timeout_;
  const FramingRules framing_;
  const std::function<void(const std::string&)> log_;
  ClientSlots slots_;
  std::string timeout_reply_;  // 408, sent when the deadline cuts a partial request
  std::string busy_reply_;     // 503 + Retry-After, to a connection past the address's limit
};

// The headers on every reply, httplib's and the guard's: no framing by other sites (the
// dashboard's pause and cancel buttons must not be clickjacked), and a Content-Security-Policy
// that lets a page load only the daemon's own files (the dashboard's scripts are under /ui/).
const std::vector<std::pair<std::string, std::string>>& security_headers();

// httplib's Server or SSLServer with its connections served by a ConnectionGuard.
template <class Base>
class GuardedServer final : public Base {
 public:
  template <class... Args>
  explicit GuardedServer(GuardSettings settings, Args&&... args)
      : Base(std::forward<Args>(args)...), guard_(std::move(settings)) {}

  // The listening socket, to raise its backlog after bind.
  int listen_fd() const { return static_cast<int>(this->svr_sock_); }

  // Serves one connected socket as an accepted connection would be, on the calling thread, and
  // closes it (the fuzz target's way in; it needs the server bound, which is "running").
  bool serve_socket(socket_t sock) { return process_and_close_socket(sock); }

 private:
  bool process_and_close_socket(socket_t sock) override {
    SSL_CTX* tls = nullptr;
    if constexpr (std::is_base_of_v<httplib::SSLServer, Base>) tls = this->ssl_context();
    ConnectionTimeouts t;
    t.read_s = this->read_timeout_sec_;
    t.write_s = this->write_timeout_sec_;
    t.keep_alive_s = this->keep_alive_timeout_sec_;
    t.keep_alive_max = this->keep_alive_max_count_;
    return guard_.serve(
        sock, tls, t, [this] { return this->svr_sock_ != INVALID_SOCKET; },
        [this](httplib::Stream& strm, bool close_connection, bool& connection_closed,
               const std::function<void(httplib::Request&)>& setup) {
          return this->process_request(strm, close_connection, connection_closed, setup);
        });
  }

  ConnectionGuard guard_;
};

}  // namespace lfdem::server
