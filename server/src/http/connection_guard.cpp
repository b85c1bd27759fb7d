// ConnectionGuard and ClientSlots: see connection_guard.hpp.
#include "http/connection_guard.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <exception>

#include "http/connection_stream.hpp"
#include "lfdem/server/problem.hpp"

namespace lfdem::server {

namespace {

// A whole response that closes the connection, with a problem+json body.
std::string closing_reply(const Problem& p, const std::string& extra_headers = {}) {
  const std::string body = p.body();
  std::string headers = extra_headers;
  for (const auto& [name, value] : security_headers()) headers += name + ": " + value + "\r\n";
  return "HTTP/1.1 " + std::to_string(p.status) + " " + reason_phrase(p.status) +
         "\r\nContent-Type: application/problem+json\r\n" + headers +
         "Content-Length: " + std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
}

// After a refusal: no more is sent, and what the client still sends is read away for a moment
// (up to 1 MiB or 500 ms), so that closing is an orderly end rather than a reset, which could
// destroy the answer before the client reads it.
void linger(socket_t sock) {
  ::shutdown(sock, SHUT_WR);
  char sink[4096];
  std::size_t left = 1 << 20;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
  while (left > 0) {
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                        until - std::chrono::steady_clock::now())
                        .count();
    pollfd p{sock, POLLIN, 0};
    if (ms <= 0 || ::poll(&p, 1, static_cast<int>(ms)) <= 0) return;
    const ssize_t n = ::recv(sock, sink, sizeof sink, MSG_DONTWAIT);
    if (n <= 0) return;
    left -= std::min(left, static_cast<std::size_t>(n));
  }
}

// The client's address, the key of its slots: "::ffff:10.0.0.1" and "10.0.0.1" are one client.
std::string client_key(socket_t sock) {
  std::string ip = peer_address(sock);
  const std::string mapped = "::ffff:";
  if (ip.rfind(mapped, 0) == 0 && ip.find('.') != std::string::npos) ip.erase(0, mapped.size());
  return ip;
}

void close_socket(socket_t sock) {
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
}

}  // namespace

bool ClientSlots::take(const std::string& address) {
  std::lock_guard<std::mutex> lock(m_);
  int& n = open_[address];
  if (n >= max_) return false;
  ++n;
  return true;
}

void ClientSlots::give_back(const std::string& address) {
  std::lock_guard<std::mutex> lock(m_);
  const auto it = open_.find(address);
  if (it == open_.end()) return;
  if (--it->second <= 0) open_.erase(it);
}

ConnectionGuard::ConnectionGuard(GuardSettings settings)
    : header_timeout_(settings.header_timeout_s),
      framing_(std::move(settings.framing)),
      log_(std::move(settings.log)),
      slots_(settings.max_per_client) {
  timeout_reply_ = closing_reply(
      Problem::of(408, "Request timeout",
                  "the request headers did not arrive within " +
                      std::to_string(settings.header_timeout_s) + " s (--header-timeout)"));
  busy_reply_ = closing_reply(
      Problem::of(503, "Service unavailable",
                  "this address has " + std::to_string(settings.max_per_client) +
                      " connections open already (--max-connections-per-client)"),
      "Retry-After: 1\r\n");
}

void ConnectionGuard::log(const std::string& line) const {
  if (!log_) return;
  try {
    log_(line);
  } catch (...) {  // a logger that cannot log must not end the request thread either
  }
}

void ConnectionGuard::refuse_framing(ConnectionStream& strm, const FramingVerdict& v) {
  const std::string reply = closing_reply(Problem::of(v.status, v.title.c_str(), v.detail, v.field));
  strm.write(reply.data(), reply.size());
  linger(strm.socket());
}

void ConnectionGuard::escaped(ConnectionStream& strm, std::size_t written_before,
                              const char* what) {
  // The text may echo request bytes: reply_text makes it valid UTF-8 and bounded.
  log("request handling threw (answered 500, connection closed): " +
      Problem::internal(what).body());
  if (strm.written() != written_before) return;  // part of an answer is out: only closing is left
  const std::string reply = closing_reply(Problem::internal("the request could not be served"));
  strm.write(reply.data(), reply.size());
  linger(strm.socket());
}

// Past the address's limit: a plain client gets the 503 in one send that does not wait (a
// fresh connection's send buffer is empty); a TLS client is closed without a handshake, which
// would cost the thread and the CPU this limit is there to save. What the client already sent
// is read away first, so closing sends an orderly end rather than a reset that could destroy
// the 503 before the client reads it.
void ConnectionGuard::refuse(socket_t sock, bool tls) {
  if (!tls) {
    [[maybe_unused]] const ssize_t n =
        ::send(sock, busy_reply_.data(), busy_reply_.size(), MSG_NOSIGNAL);
  }
  ::shutdown(sock, SHUT_WR);
  char sink[4096];
  for (int i = 0; i < 16 && ::recv(sock, sink, sizeof sink, MSG_DONTWAIT) > 0; ++i) {
  }
  ::close(sock);
}

bool ConnectionGuard::serve(socket_t sock, SSL_CTX* tls, const ConnectionTimeouts& timeouts,
                            const std::function<bool()>& running, const ServeRequest& process) {
  const int flags = ::fcntl(sock, F_GETFL, 0);
  ::fcntl(sock, F_SETFL, flags | O_NONBLOCK);
  const std::string client = client_key(sock);
  if (!slots_.take(client)) {
    refuse(sock, tls != nullptr);
    return false;
  }
  SSL* ssl = tls ? SSL_new(tls) : nullptr;
  ConnectionStream strm(sock, ssl, timeouts.read_s, timeouts.write_s, timeout_reply_, running);
  strm.arm(ConnectionStream::Clock::now() + header_timeout_);
  bool ret = false;
  if (!tls || (ssl && strm.accept_tls())) {
    const std::function<void(httplib::Request&)> headers_in = [&](httplib::Request& req) {
      strm.disarm();
      req.ssl = ssl;
    };
    // httplib's keep-alive loop, with the framing check before each request and the deadline
    // re-armed after each response.
    for (size_t left = timeouts.keep_alive_max;
         left > 0 && running() && strm.wait_for_request(timeouts.keep_alive_s);
         --left) {
      ret = false;
      const ConnectionStream::Head got = strm.read_head();
      if (got == ConnectionStream::Head::ended) break;
      const FramingVerdict v = got == ConnectionStream::Head::oversized
                                   ? oversized_head(strm.head())
                                   : check_head(strm.head(), framing_);
      if (!v.ok()) {
        strm.disarm();
        refuse_framing(strm, v);
        break;
      }
      const std::size_t consumed = strm.consumed();
      const std::size_t written = strm.written();
      bool connection_closed = false;
      try {
        ret = process(strm, left == 1, connection_closed, headers_in);
      } catch (const std::exception& e) {
        escaped(strm, written, e.what());
        break;
      } catch (...) {
        escaped(strm, written, "an exception that is not a std::exception");
        break;
      }
      if (!ret || connection_closed || strm.expired()) break;
      // httplib left part of the framed request unread (a refusal before the body): the rest
      // must not be taken for the next request.
      if (strm.consumed() - consumed != strm.head().size() + v.body_bytes) break;
      strm.arm(ConnectionStream::Clock::now() + header_timeout_);
    }
  }
  if (ssl) {
    if (ret) SSL_shutdown(ssl);  // one try: close_notify on a clean end, as httplib does
    SSL_free(ssl);
  }
  close_socket(sock);
  slots_.give_back(client);
  return ret;
}

}  // namespace lfdem::server

namespace lfdem::server {

const std::vector<std::pair<std::string, std::string>>& security_headers() {
  static const std::vector<std::pair<std::string, std::string>> headers = {
      {"X-Frame-Options", "DENY"},
      {"Content-Security-Policy",
       // Inline styles stay allowed: the dashboard sets bar widths with style attributes.
       "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
       "img-src 'self' data:; "
       "connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'self'"},
      {"X-Content-Type-Options", "nosniff"},
      {"Referrer-Policy", "no-referrer"}};
  return headers;
}

}  // namespace lfdem::server
