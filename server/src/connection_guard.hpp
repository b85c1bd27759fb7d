// What every accepted connection of lfdemd passes before and while httplib parses its
// requests: a limit of connections per client address (--max-connections-per-client) and a
// deadline for each request's header block (--header-timeout).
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

namespace lfdem::server {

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

class ConnectionGuard {
 public:
  ConnectionGuard(int header_timeout_s, int max_per_client);

  // Serves one accepted connection until it ends and closes it. `tls` null: plain HTTP.
  // `running` turns false when the server stops. Returns the last request's outcome.
  bool serve(socket_t sock, SSL_CTX* tls, const ConnectionTimeouts& timeouts,
             const std::function<bool()>& running, const ServeRequest& process);

 private:
  void refuse(socket_t sock, bool tls);

  const std::chrono::seconds header_timeout_;
  ClientSlots slots_;
  std::string timeout_reply_;  // 408, sent when the deadline cuts a partial request
  std::string busy_reply_;     // 503 + Retry-After, to a connection past the address's limit
};

// httplib's Server or SSLServer with its connections served by a ConnectionGuard.
template <class Base>
class GuardedServer final : public Base {
 public:
  template <class... Args>
  GuardedServer(int header_timeout_s, int max_per_client, Args&&... args)
      : Base(std::forward<Args>(args)...), guard_(header_timeout_s, max_per_client) {}

  // The listening socket, to raise its backlog after bind.
  int listen_fd() const { return static_cast<int>(this->svr_sock_); }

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
